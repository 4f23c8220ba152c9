//! What each engine was told for one case: the pair parameters in demx's terms, the lines of
//! the LIGGGHTS and LAMMPS decks that set them, and YADE's per-material values — the
//! translation users most often get wrong between codes. Gathered once as data, so `report.md` and `report.html` show
//! the same block; options are spelled as the case file spells them (`coulomb_limit =
//! "spring"`), so a reader can copy them into a case.

use std::fmt::Write as _;

use crate::case::Case;

/// The columns of the pair table.
pub const PAIR_COLUMNS: [&str; 11] = [
    "pair",
    "contact",
    "k_n (N/m)",
    "k_t (N/m)",
    "η_n (N·s/m)",
    "η_t (N·s/m)",
    "E* (Pa)",
    "G* (Pa)",
    "β",
    "μ",
    "target e",
];

/// The parameter block of one case.
pub struct Told {
    /// The step, its origin and the skin, with units.
    pub step: String,
    /// The case's `[contact]` section as TOML, in the case file's spelling.
    pub contact: String,
    /// One row per particle pair and particle–wall pair, [`PAIR_COLUMNS`] wide.
    pub pairs: Vec<Vec<String>>,
    /// The LIGGGHTS deck's lines that set the contact, or why LIGGGHTS cannot run the case.
    pub liggghts: Result<String, String>,
    /// YADE's materials (JSON from case.json), or why YADE cannot run the case.
    pub yade: Result<String, String>,
    /// YADE's caveats and not-comparable notes for the case.
    pub yade_notes: Vec<String>,
    /// The LAMMPS deck's lines that set the contact, or why LAMMPS cannot run the case.
    pub lammps: Result<String, String>,
}

/// The lines of a deck (`in.*`, the first file) that start with one of `heads`, or that are a
/// fix whose line holds one of `fixes`.
fn deck_lines(deck: &[u8], heads: &[&str], fixes: &[&str]) -> String {
    let text = String::from_utf8_lossy(deck);
    let lines: Vec<&str> = text
        .lines()
        .filter(|l| {
            let l = l.trim_start();
            heads.iter().any(|h| l.starts_with(h))
                || (l.starts_with("fix") && fixes.iter().any(|f| l.contains(f)))
        })
        .collect();
    lines.join("\n")
}

/// How YADE's materials read (shown above them).
pub const YADE_NOTE: &str = "materials of case.json: for the linear law ViscElMat combines two materials in series, so each holds twice a same-material pair's value; for Hertz, E and ν per material and the damping per pair";

fn number(v: Option<f64>) -> String {
    v.map_or("—".into(), super::compare::number)
}

/// Gathers the block for `case`.
pub fn told(case: &Case) -> Told {
    let step = format!("{}; skin = {:e} m", case.timestep.describe(), case.skin);
    let contact = contact_section(case);
    let pairs = pair_rows(case);
    let liggghts = crate::engine::liggghts::deck::generate(case)
        .map(|d| {
            deck_lines(
                &d.files[0].1,
                &["pair_style", "timestep", "neighbor"],
                &["property/global", "wall/gran"],
            )
        })
        .map_err(|e| e.to_string());
    let lammps = crate::engine::lammps::deck::generate(case)
        .map(|d| {
            deck_lines(
                &d.files[0].1,
                &["pair_style", "pair_coeff", "timestep", "neighbor"],
                &["wall/gran"],
            )
        })
        .map_err(|e| e.to_string());
    let (yade, yade_notes) = yade_materials(case);
    Told {
        step,
        contact,
        pairs,
        liggghts,
        yade,
        yade_notes,
        lammps,
    }
}

/// The case's `[contact]` section as TOML, with what its `attraction` means.
fn contact_section(case: &Case) -> String {
    toml::to_string(&case.file.contact)
        .map(|t| {
            let attraction = if case.attraction {
                "the normal force may turn attractive"
            } else {
                "the normal force is clipped at zero"
            };
            format!(
                "[contact]\n{t}# attraction = {}: {attraction}\n",
                case.attraction
            )
        })
        .unwrap_or_else(|e| format!("(the contact section cannot be written: {e})"))
}

/// One [`PAIR_COLUMNS`] row per particle pair (each unordered pair once) and per particle–wall
/// pair of materials the case has parameters for.
fn pair_rows(case: &Case) -> Vec<Vec<String>> {
    let mut pairs = Vec::new();
    let n = case.materials.len();
    for (kind, table) in [
        ("particle", &case.pairs.particle),
        ("wall", &case.pairs.wall),
    ] {
        for a in 0..n {
            for b in 0..n {
                if kind == "particle" && b < a {
                    continue;
                }
                let Some(p) = &table[a * n + b] else { continue };
                let (kn, kt, en, et) = p.linear.map_or((None, None, None, None), |l| {
                    (Some(l.k_n), Some(l.k_t), Some(l.eta_n), Some(l.eta_t))
                });
                let (es, gs, beta) = p.hertz.map_or((None, None, None), |h| {
                    (Some(h.e_star), Some(h.g_star), Some(h.beta))
                });
                pairs.push(vec![
                    format!("{} – {}", case.materials[a].name, case.materials[b].name),
                    kind.to_string(),
                    number(kn),
                    number(kt),
                    number(en),
                    number(et),
                    number(es),
                    number(gs),
                    number(beta),
                    number(Some(p.mu)),
                    number(p.restitution),
                ]);
            }
        }
    }
    pairs
}

/// YADE's materials (pretty JSON from the script's case.json) and its caveats and
/// not-comparable notes, or why YADE cannot run the case.
fn yade_materials(case: &Case) -> (Result<String, String>, Vec<String>) {
    match crate::engine::yade::script::generate(case) {
        Ok(sc) => {
            let materials = sc
                .files
                .iter()
                .find(|(n, _)| n == crate::engine::yade::script::DATA)
                .and_then(|(_, b)| serde_json::from_slice::<serde_json::Value>(b).ok())
                .as_ref()
                .and_then(|d| d.get("materials"))
                .map(|m| serde_json::to_string_pretty(m).unwrap_or_default())
                .unwrap_or_else(|| "(no materials in case.json)".into());
            let notes = sc.caveats.iter().chain(&sc.not_comparable).cloned();
            (Ok(materials), notes.collect())
        }
        Err(e) => (Err(e.to_string()), Vec::new()),
    }
}

/// Markdown table cell: no pipes or line breaks from messages.
pub fn cell(s: &str) -> String {
    s.replace('|', "\\|").replace('\n', " ")
}

/// The block as Markdown.
pub fn markdown(t: &Told) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "{}. The case's contact options:\n\n```toml\n{}```\n",
        t.step, t.contact
    );
    s.push_str(&super::report::markdown_table(&PAIR_COLUMNS, &t.pairs));
    match &t.liggghts {
        Ok(lines) => {
            let _ = writeln!(s, "\nLIGGGHTS was told:\n\n```\n{lines}\n```");
        }
        Err(e) => {
            let _ = writeln!(s, "\nLIGGGHTS: not comparable — {}", cell(e));
        }
    }
    match &t.yade {
        Ok(materials) => {
            let _ = writeln!(
                s,
                "\nYADE was told ({YADE_NOTE}):\n\n```json\n{materials}\n```"
            );
        }
        Err(e) => {
            let _ = writeln!(s, "\nYADE: not comparable — {}", cell(e));
        }
    }
    for n in &t.yade_notes {
        let _ = writeln!(s, "\n- YADE: {}", cell(n));
    }
    match &t.lammps {
        Ok(lines) => {
            let _ = writeln!(s, "\nLAMMPS was told:\n\n```\n{lines}\n```");
        }
        Err(e) => {
            let _ = writeln!(s, "\nLAMMPS: not comparable — {}", cell(e));
        }
    }
    s
}
