//! Published curves a suite can name (`reference = { published = "…" }`): Chung & Ooi's (2011)
//! results for tests 4, 5 and 6 across the micro-slip range, digitised from the paper's figures
//! (docs/verification.md §1, "The micro-slip references").
//!
//! Reference: Y.C. Chung and J.Y. Ooi, *Benchmark tests for verifying discrete element modelling
//! codes at particle impact level*, Granular Matter 13 (2011) 643–656. The numbers were read off
//! the paper's figures by the Kratos Multiphysics project (repository KratosMultiphysics/Kratos,
//! the files each table names); the tables below hold those readings, nothing else.
//!
//! The paper ran each test at nominal abscissae — incidence angles 5°, 10° … 85° in test 4, the
//! tangential speeds behind Ψ in test 5, the spins behind x in test 6 — and the digitised
//! abscissae are those values read back with a small error (up to 0.26° in test 4, 0.12 in Ψ,
//! 0.023 in x). So a run is compared with the digitised point whose abscissa is nearest its own,
//! when it lies within a quarter of that point's spacing from its neighbours
//! ([`Curve::at_nominal`]): far more than the reading error, and never ambiguous between two
//! points. A run between the paper's points has no reference.

use std::f64::consts::PI;

/// What a curve's abscissa is, and how a case's impact gives it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Abscissa {
    /// Test 4: θ = atan(|v_t|/|v_n|), the incoming velocity's angle from the contact normal, °.
    IncidenceAngle,
    /// Test 5: Ψ = |v_t|/(μ|v_n|), μ the impact pair's friction.
    TangentialSpeedRatio,
    /// Test 6: x = 3.5 μ (1 + e)|v_n|/(R|ω₀|), e the pair's input restitution and R the
    /// sphere's radius.
    SpinRatio,
}

/// The impact as the case sets it up: what an abscissa, or the conversion of an ordinate into
/// a metric's units, needs.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Approach {
    /// |v_n|: the incoming velocity relative to the target along the contact normal, m/s.
    pub normal_speed: f64,
    /// |v_t|: its tangential part, m/s.
    pub tangential_speed: f64,
    /// |ω₀|: the sphere's spin, rad/s.
    pub spin: f64,
    /// R: the sphere's radius, m.
    pub radius: f64,
    /// μ: the pair's friction.
    pub friction: f64,
    /// e: the pair's input restitution, when it was given one.
    pub restitution: Option<f64>,
}

impl Abscissa {
    /// The axis label.
    pub fn label(self) -> &'static str {
        match self {
            Abscissa::IncidenceAngle => "incidence angle θ, °",
            Abscissa::TangentialSpeedRatio => "Ψ = v_t/(μ v_n)",
            Abscissa::SpinRatio => "x = 3.5 μ (1 + e) v_n/(R ω₀)",
        }
    }

    /// A value for a message: `θ = 5.000°`, `Ψ = 0.6667`, `x = 2.1000`.
    pub fn show(self, x: f64) -> String {
        match self {
            Abscissa::IncidenceAngle => format!("θ = {x:.3}°"),
            Abscissa::TangentialSpeedRatio => format!("Ψ = {x:.4}"),
            Abscissa::SpinRatio => format!("x = {x:.4}"),
        }
    }

    /// The abscissa of an impact; `Err` says why it has none.
    pub fn of(self, a: &Approach) -> Result<f64, String> {
        let positive = |what: &str, v: f64| {
            if v > 0.0 && v.is_finite() {
                Ok(v)
            } else {
                Err(format!("{} needs {what} > 0, got {v}", self.label()))
            }
        };
        match self {
            Abscissa::IncidenceAngle => {
                let v_n = positive("a normal approach speed", a.normal_speed)?;
                Ok(a.tangential_speed.atan2(v_n) * 180.0 / PI)
            }
            Abscissa::TangentialSpeedRatio => {
                let v_n = positive("a normal approach speed", a.normal_speed)?;
                Ok(a.tangential_speed / (positive("friction", a.friction)? * v_n))
            }
            Abscissa::SpinRatio => {
                let e = a.restitution.ok_or_else(|| {
                    format!(
                        "{} needs the pair's restitution e, and the pair was given none",
                        self.label()
                    )
                })?;
                let slip = positive("a spin", a.spin)? * a.radius;
                Ok(3.5 * a.friction * (1.0 + e) * a.normal_speed / slip)
            }
        }
    }
}

/// What a curve's ordinate is, the metric of metrics.json it is compared as, and how a digitised
/// value becomes that metric's number. demx reports a spin about n × t (n towards the target, t
/// along the incoming slip), so friction drives it negative (docs/verification.md §1, "Spin
/// sign"); every spin series here is read in that sense.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Ordinate {
    /// e_t = v′_t/v_t of the centre (`impact.restitution_tangential`).
    TangentialRestitution,
    /// ω′ in rad/s (`impact.spin_after`).
    ReboundSpin,
    /// θ′, the rebound angle of the contact point's velocity, ° (`impact.rebound_angle_deg`).
    ReboundAngle,
    /// Rω′/(μ v_n), compared as ω′ = (Rω′/(μ v_n)) μ v_n/R in rad/s (`impact.spin_after`).
    ScaledReboundSpin,
    /// Ψ′ = v′_t,contact/(μ v′_n), compared as the rebound angle it is, θ′ = atan(μ Ψ′), °
    /// (`impact.rebound_angle_deg`: tan θ′ = v′_t,contact/v′_n).
    ScaledReboundSlip,
    /// β = −v′_t,contact/v_t,contact (`impact.restitution_contact_point`).
    ContactPointRestitution,
}

impl Ordinate {
    /// The metrics.json path the ordinate is compared as.
    pub fn metric(self) -> &'static str {
        match self {
            Ordinate::TangentialRestitution => "impact.restitution_tangential",
            Ordinate::ReboundSpin | Ordinate::ScaledReboundSpin => "impact.spin_after",
            Ordinate::ReboundAngle | Ordinate::ScaledReboundSlip => "impact.rebound_angle_deg",
            Ordinate::ContactPointRestitution => "impact.restitution_contact_point",
        }
    }

    /// The quantity as the paper plots it.
    pub fn label(self) -> &'static str {
        match self {
            Ordinate::TangentialRestitution => "e_t",
            Ordinate::ReboundSpin => "ω′ (rad/s)",
            Ordinate::ReboundAngle => "θ′ (°)",
            Ordinate::ScaledReboundSpin => "Rω′/(μ v_n)",
            Ordinate::ScaledReboundSlip => "Ψ′",
            Ordinate::ContactPointRestitution => "β",
        }
    }

    /// A digitised value `y` as the number [`Ordinate::metric`] reports for the impact `a`.
    pub fn to_metric(self, y: f64, a: &Approach) -> f64 {
        match self {
            Ordinate::ScaledReboundSpin => y * a.friction * a.normal_speed / a.radius,
            Ordinate::ScaledReboundSlip => (a.friction * y).atan() * 180.0 / PI,
            _ => y,
        }
    }
}

/// One digitised series of the paper.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Curve {
    /// The name a suite gives (`chung_ooi_test4_rebound_spin`).
    pub name: &'static str,
    /// The test and the series, as the paper labels it.
    pub series: &'static str,
    /// Where the digitised numbers come from: the Kratos folder and file.
    pub digitised_in: (&'static str, &'static str),
    /// What the abscissa is.
    pub abscissa: Abscissa,
    /// What the ordinate is.
    pub ordinate: Ordinate,
    /// The digitised points (abscissa, ordinate), in increasing abscissa.
    pub points: &'static [(f64, f64)],
    /// How well the digitised ordinates can be read, in the ordinate's units: a bound on the
    /// deviation of the curve's gross-sliding points from the closed form there, which the
    /// unit tests assert (docs/verification.md §1, "The micro-slip references"). A comparison
    /// cannot be held closer than this.
    pub reading: f64,
}

/// How far from a digitised point a run's abscissa may lie and still be that point, as a share
/// of the smaller gap to the point's neighbours.
const SLACK: f64 = 0.25;

impl Curve {
    /// The ordinate of the digitised point nearest `x`, when `x` is within the slack of it (a
    /// quarter of the smaller gap to its neighbours): the paper's value at the nominal abscissa
    /// the digitised point stands for. `None` between the paper's points and outside them.
    pub fn at_nominal(&self, x: f64) -> Option<f64> {
        let p = self.points;
        let k = (0..p.len()).min_by(|&i, &j| (p[i].0 - x).abs().total_cmp(&(p[j].0 - x).abs()))?;
        let gap = [
            k.checked_sub(1).map(|i| p[k].0 - p[i].0),
            p.get(k + 1).map(|q| q.0 - p[k].0),
        ]
        .into_iter()
        .flatten()
        .fold(f64::INFINITY, f64::min);
        ((p[k].0 - x).abs() <= SLACK * gap).then_some(p[k].1)
    }

    /// The digitised curve at `x` by linear interpolation between its points; `None` outside
    /// them.
    pub fn interpolate(&self, x: f64) -> Option<f64> {
        self.points.windows(2).find_map(|w| {
            let ((x0, y0), (x1, y1)) = (w[0], w[1]);
            (x0 <= x && x <= x1).then(|| y0 + (y1 - y0) * (x - x0) / (x1 - x0))
        })
    }

    /// The smallest and largest digitised abscissa.
    pub fn range(&self) -> (f64, f64) {
        let first = self.points.first().map_or(f64::NAN, |p| p.0);
        let last = self.points.last().map_or(f64::NAN, |p| p.0);
        (first, last)
    }
}

/// The error of a model's curve against a published one, Σ|model − reference| / Σ|reference|
/// over (model, reference) pairs: the whole-curve measure Kratos' Chung & Ooi benchmarks report.
/// `None` without pairs or when every reference is zero.
pub fn aggregate_error(pairs: &[(f64, f64)]) -> Option<f64> {
    let total: f64 = pairs.iter().map(|(_, r)| r.abs()).sum();
    let off: f64 = pairs.iter().map(|(m, r)| (m - r).abs()).sum();
    (total > 0.0).then(|| off / total)
}

/// Chung & Ooi (2011), test 4 (an aluminium-oxide sphere, R = 2.5 mm, at 3.9 m/s on a rigid
/// plane, μ = 0.092, e = 0.98): the tangential restitution e_t = v′_t/v_t against the incidence
/// angle θ (°), the paper's series "Al. oxide". Digitised in Kratos,
/// `applications/DEMApplication/tests/DEM3D_chung_ooi_tests/test4_data/paper_data/benchmark4_graph1.dat`
/// (series "# Oxide"; the same numbers as `benchmark4_graph1_ref.dat`).
const TEST4_TANGENTIAL_RESTITUTION: [(f64, f64); 13] = [
    (5.168316831683168, 0.9481054365733115),
    (10.158415841584159, 0.6869851729818782),
    (14.990099009900987, 0.6243822075782538),
    (20.059405940594054, 0.6161449752883033),
    (25.04950495049505, 0.6342668863261945),
    (30.118811881188115, 0.6836902800658979),
    (35.02970297029702, 0.7372322899505768),
    (40.01980198019801, 0.7808896210873147),
    (50.0, 0.8451400329489293),
    (59.98019801980197, 0.8929159802306426),
    (69.96039603960395, 0.9316309719934104),
    (80.01980198019803, 0.9662273476112028),
    (85.009900990099, 0.9827018121911039),
];

/// Chung & Ooi (2011), test 4 (aluminium oxide, as above): the rebound spin ω′ (rad/s, negative:
/// friction drives it against n × t) against θ (°), the paper's series "Al. oxide". Digitised in
/// Kratos, `applications/DEMApplication/tests/DEM3D_chung_ooi_tests/test4_data/paper_data/benchmark4_graph2_ref.dat`.
const TEST4_REBOUND_SPIN: [(f64, f64); 13] = [
    (4.950690335305719, -19.266055045871674),
    (10.07889546351085, -212.99694189602457),
    (14.970414201183434, -377.8287461773701),
    (19.94082840236687, -510.5504587155963),
    (24.911242603550292, -599.388379204893),
    (29.960552268244577, -616.5137614678899),
    (34.93096646942801, -582.2629969418961),
    (39.98027613412229, -544.8012232415903),
    (50.0, -457.03363914373097),
    (60.01972386587771, -357.4923547400612),
    (69.96055226824458, -246.17737003058113),
    (80.05917159763312, -126.29969418960255),
    (85.02958579881656, -63.14984709480133),
];

/// Chung & Ooi (2011), test 4 (aluminium oxide, as above): the rebound angle θ′ of the contact
/// point's velocity (°, negative where the contact point comes back against its incoming slip)
/// against θ (°), the paper's series "Al. oxide". Digitised in Kratos,
/// `applications/DEMApplication/tests/DEM3D_chung_ooi_tests/test4_data/paper_data/benchmark4_graph3_ref.dat`.
const TEST4_REBOUND_ANGLE: [(f64, f64); 13] = [
    (4.90098020815044, 3.761329305135959),
    (9.95883004680055, -1.5558912386706965),
    (14.93458215524705, -5.543806646525681),
    (19.987588469991344, -7.537764350453173),
    (24.95752834975086, -7.537764350453173),
    (29.921656000823397, -3.5498489425981887),
    (34.96158480102198, 3.4290030211480342),
    (39.91965804721225, 11.570996978851966),
    (49.833624953835155, 29.350453172205434),
    (59.98710411760076, 47.79456193353474),
    (69.74220344011286, 64.57703927492447),
    (79.82181886431474, 78.70090634441087),
    (84.78328257723908, 84.5166163141994),
];

/// Chung & Ooi (2011), test 5 (a steel sphere, R = 10 µm, on a rigid plane at v_n = 5 m/s and
/// v_t = 0.1 … 30 m/s, μ = 0.3, e = 1): the scaled rebound spin Rω′/(μ v_n) (→ −2.5(1 + e) = −5
/// in gross sliding) against Ψ = v_t/(μ v_n), the paper's series "Steel". Digitised in Kratos,
/// `applications/DEMApplication/tests/DEM3D_chung_ooi_tests/paper_data_5_to_8/benchmark5_graph2.dat`
/// (series "#Steel").
const TEST5_REBOUND_SPIN: [(f64, f64); 15] = [
    (0.057803468208093456, -0.10551987923064288),
    (0.3526011560693654, -0.43012350700446644),
    (0.6820809248554922, -0.8196610010403063),
    (0.9942196531791918, -1.2498032804837034),
    (1.3410404624277468, -1.663688627812933),
    (1.6878612716763017, -2.0938121348173993),
    (2.000000000000001, -2.5239544142607966),
    (2.329479768786128, -2.9784445469975838),
    (2.9884393063583827, -3.9036629721463942),
    (3.31791907514451, -4.293200466182235),
    (3.994219653179192, -4.836812752743515),
    (5.0, -5.006769028604505),
    (6.00578034682081, -5.0062246278755085),
    (10.011560693641618, -5.004056411178989),
    (20.0, -4.990530868929269),
];

/// Chung & Ooi (2011), test 5 (as above): Rω′/(μ v_n) against Ψ, the paper's finite-element
/// series "FEM", at Ψ = tan(5°k)/μ, k = 0 … 16 (the digitised Ψ lie up to 0.12 below those).
/// Kratos' whole-range comparison of test 5 uses this series. Digitised in Kratos,
/// `applications/DEMApplication/tests/DEM3D_chung_ooi_tests/paper_data_5_to_8/benchmark5_graph2.dat`
/// (series "#FEM").
const TEST5_REBOUND_SPIN_FEM: [(f64, f64); 17] = [
    (0.005780346820809967, 0.0),
    (0.31791907514450957, -0.1865698843148451),
    (0.5953757225433538, -0.4056348604190947),
    (0.8901734104046253, -0.665285849491971),
    (1.1849710982658972, -0.9817703974281762),
    (1.5317919075144517, -1.3550603455693138),
    (1.895953757225434, -1.7932935461919333),
    (2.2774566473988447, -2.320827238808889),
    (2.7630057803468215, -2.856423693946671),
    (3.300578034682081, -3.4407064694517673),
    (3.890173410404625, -4.041199245973703),
    (4.687861271676301, -4.568507669323489),
    (5.658959537572255, -4.94145971356387),
    (7.028901734104048, -4.940718202226099),
    (9.040462427745666, -4.972105720118581),
    (12.335260115606935, -4.970322338420145),
    (18.80346820809249, -4.9749403583971485),
];

/// Chung & Ooi (2011), test 5 (steel, as above): the scaled rebound velocity of the contact
/// point Ψ′ = v′_t,contact/(μ v′_n) (→ Ψ − 3.5(1 + e) = Ψ − 7 in gross sliding) against Ψ, the
/// paper's series "Steel". Digitised in Kratos' older benchmark tree,
/// `applications/DEM_application/test_examples/basic_benchmarks/paper_data/benchmark5_graph1.dat`
/// (series "#Steel").
const TEST5_REBOUND_SURFACE_VELOCITY: [(f64, f64); 15] = [
    (0.0664652567975832, -0.08000000000000007),
    (0.3323262839879155, -0.28000000000000025),
    (0.6706948640483383, -0.49333333333333407),
    (1.0090634441087611, -0.7466666666666661),
    (1.3353474320241694, -1.0),
    (1.6616314199395772, -1.2666666666666666),
    (2.0, -1.5333333333333332),
    (2.350453172205438, -1.8133333333333326),
    (2.990936555891238, -2.4399999999999995),
    (3.3413897280966762, -2.6933333333333334),
    (4.006042296072506, -2.786666666666667),
    (4.996978851963746, -2.0),
    (6.0, -1.0133333333333328),
    (9.987915407854985, 3.013333333333333),
    (12.9607250755287, 6.013333333333334),
];

/// Chung & Ooi (2011), test 6 (an aluminium-alloy sphere, R = 0.1 m, dropped at v_n = 0.2 m/s
/// with spin ω₀ onto a rigid plane, μ = 0.4, e = 0.5): β = −v′_t,contact/v_t,contact (→ x − 1 in
/// gross sliding, x < 1) against x = 3.5 μ (1 + e) v_n/(R ω₀), the paper's series "Al. alloy".
/// Digitised in Kratos,
/// `applications/DEMApplication/tests/DEM3D_chung_ooi_tests/paper_data_5_to_8/benchmark6_graph1.dat`
/// (series "#Al. alloy").
const TEST6_BETA: [(f64, f64); 17] = [
    (0.17621145374449387, -0.8200274348422496),
    (0.35242290748898686, -0.6334705075445815),
    (0.5506607929515415, -0.4447187928669407),
    (0.7709251101321586, -0.24279835390946491),
    (0.9691629955947132, -0.027709190672153494),
    (1.1894273127753303, 0.09739368998628262),
    (1.4537444933920707, 0.11934156378600824),
    (1.7400881057268727, 0.09958847736625531),
    (2.0925110132158586, 0.057887517146776424),
    (2.4889867841409696, 0.005212620027434944),
    (2.995594713656388, -0.04965706447187923),
    (3.6343612334801767, -0.10013717421124824),
    (4.515418502202644, -0.13964334705075443),
    (5.748898678414097, -0.17475994513031534),
    (7.819383259911897, -0.2076817558299039),
    (11.894273127753305, -0.2581618655692728),
    (24.00881057268723, -0.34156378600823023),
];

/// Kratos' folder of the test 4 files.
const KRATOS_TEST4: &str =
    "applications/DEMApplication/tests/DEM3D_chung_ooi_tests/test4_data/paper_data";
/// Kratos' folder of the test 5 and 6 files.
const KRATOS_TEST5_TO_8: &str =
    "applications/DEMApplication/tests/DEM3D_chung_ooi_tests/paper_data_5_to_8";

/// Every curve.
pub static CURVES: [Curve; 7] = [
    Curve {
        name: "chung_ooi_test4_tangential_restitution",
        series: "Chung & Ooi (2011) test 4, Al. oxide",
        digitised_in: (KRATOS_TEST4, "benchmark4_graph1.dat"),
        abscissa: Abscissa::IncidenceAngle,
        ordinate: Ordinate::TangentialRestitution,
        points: &TEST4_TANGENTIAL_RESTITUTION,
        reading: 0.003,
    },
    Curve {
        name: "chung_ooi_test4_rebound_spin",
        series: "Chung & Ooi (2011) test 4, Al. oxide",
        digitised_in: (KRATOS_TEST4, "benchmark4_graph2_ref.dat"),
        abscissa: Abscissa::IncidenceAngle,
        ordinate: Ordinate::ReboundSpin,
        points: &TEST4_REBOUND_SPIN,
        reading: 3.5,
    },
    Curve {
        name: "chung_ooi_test4_rebound_angle",
        series: "Chung & Ooi (2011) test 4, Al. oxide",
        digitised_in: (KRATOS_TEST4, "benchmark4_graph3_ref.dat"),
        abscissa: Abscissa::IncidenceAngle,
        ordinate: Ordinate::ReboundAngle,
        points: &TEST4_REBOUND_ANGLE,
        reading: 0.6,
    },
    Curve {
        name: "chung_ooi_test5_rebound_spin",
        series: "Chung & Ooi (2011) test 5, steel",
        digitised_in: (KRATOS_TEST5_TO_8, "benchmark5_graph2.dat"),
        abscissa: Abscissa::TangentialSpeedRatio,
        ordinate: Ordinate::ScaledReboundSpin,
        points: &TEST5_REBOUND_SPIN,
        reading: 0.01,
    },
    Curve {
        name: "chung_ooi_test5_rebound_spin_fem",
        series: "Chung & Ooi (2011) test 5, FEM",
        digitised_in: (KRATOS_TEST5_TO_8, "benchmark5_graph2.dat"),
        abscissa: Abscissa::TangentialSpeedRatio,
        ordinate: Ordinate::ScaledReboundSpin,
        points: &TEST5_REBOUND_SPIN_FEM,
        reading: 0.06,
    },
    Curve {
        name: "chung_ooi_test5_rebound_surface_velocity",
        series: "Chung & Ooi (2011) test 5, steel",
        digitised_in: (
            "applications/DEM_application/test_examples/basic_benchmarks/paper_data",
            "benchmark5_graph1.dat",
        ),
        abscissa: Abscissa::TangentialSpeedRatio,
        ordinate: Ordinate::ScaledReboundSlip,
        points: &TEST5_REBOUND_SURFACE_VELOCITY,
        reading: 0.015,
    },
    Curve {
        name: "chung_ooi_test6_beta",
        series: "Chung & Ooi (2011) test 6, Al. alloy",
        digitised_in: (KRATOS_TEST5_TO_8, "benchmark6_graph1.dat"),
        abscissa: Abscissa::SpinRatio,
        ordinate: Ordinate::ContactPointRestitution,
        points: &TEST6_BETA,
        reading: 0.008,
    },
];

/// The names a suite may use.
pub const NAMES: [&str; 7] = [
    "chung_ooi_test4_tangential_restitution",
    "chung_ooi_test4_rebound_spin",
    "chung_ooi_test4_rebound_angle",
    "chung_ooi_test5_rebound_spin",
    "chung_ooi_test5_rebound_spin_fem",
    "chung_ooi_test5_rebound_surface_velocity",
    "chung_ooi_test6_beta",
];

/// The paper's nominal abscissae: test 4's incidence angles (13 of 5° … 85°), test 5's
/// tangential speeds over μ v_n = 1.5 m/s (steel) or tan(5°k)/μ (FEM), test 6's x at
/// ω₀ = v_n tan(5°k)/R, x = 2.1 cot(5°k).
const TEST4_ANGLES: [f64; 13] = [
    5.0, 10.0, 15.0, 20.0, 25.0, 30.0, 35.0, 40.0, 50.0, 60.0, 70.0, 80.0, 85.0,
];
const TEST5_STEEL_SPEEDS: [f64; 16] = [
    0.1, 0.5, 1.0, 1.5, 2.0, 2.5, 3.0, 3.5, 4.5, 5.0, 6.0, 7.5, 9.0, 15.0, 19.5, 30.0,
];

fn steel_psi(keep: impl Fn(f64) -> bool) -> Vec<f64> {
    TEST5_STEEL_SPEEDS
        .iter()
        .map(|v| v / 1.5)
        .filter(|&p| keep(p))
        .collect()
}

fn fem_psi() -> Vec<f64> {
    (0..17)
        .map(|k| (5.0 * k as f64).to_radians().tan() / 0.3)
        .collect()
}

fn test6_x() -> Vec<f64> {
    (1..=17)
        .rev()
        .map(|k| 2.1 / (5.0 * k as f64).to_radians().tan())
        .collect()
}

/// Each curve's nominal abscissae, in the order of its points: the runs the paper made, which a
/// comparison repeats ([`Curve::at_nominal`] finds each one's point).
pub fn nominal(c: &Curve) -> Vec<f64> {
    match c.name {
        "chung_ooi_test5_rebound_spin" => steel_psi(|p| (p - 13.0).abs() > 1e-9),
        "chung_ooi_test5_rebound_surface_velocity" => steel_psi(|p| p < 14.0),
        "chung_ooi_test5_rebound_spin_fem" => fem_psi(),
        "chung_ooi_test6_beta" => test6_x(),
        _ => TEST4_ANGLES.to_vec(),
    }
}

/// The curve of that name.
pub fn curve(name: &str) -> Option<&'static Curve> {
    CURVES.iter().find(|c| c.name == name)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The largest |digitised − limit| over the points of `name` whose nominal abscissa is in
    /// the sliding range, and how many there are; the limit at the nominal abscissa, as
    /// [`Curve::at_nominal`] compares.
    fn sliding_deviation(
        name: &str,
        sliding: impl Fn(f64) -> bool,
        limit: impl Fn(f64) -> f64,
    ) -> (f64, usize) {
        let c = curve(name).unwrap();
        let mut worst = (0.0_f64, 0);
        for (x, p) in nominal(c)
            .into_iter()
            .zip(c.points)
            .filter(|(x, _)| sliding(*x))
        {
            worst = (worst.0.max((p.1 - limit(x)).abs()), worst.1 + 1);
        }
        eprintln!(
            "{name}: {} sliding points, max deviation {:.4}",
            worst.1, worst.0
        );
        worst
    }

    #[test]
    fn every_curve_is_named_sorted_and_compared_as_a_metric() {
        let names: Vec<&str> = CURVES.iter().map(|c| c.name).collect();
        assert_eq!(names, NAMES);
        for c in &CURVES {
            assert!(c.points.len() >= 13, "{}", c.name);
            assert!(
                c.points.windows(2).all(|w| w[0].0 < w[1].0),
                "{}: not sorted in x",
                c.name
            );
            assert!(c.ordinate.metric().starts_with("impact."), "{}", c.name);
            assert_eq!(curve(c.name), Some(c));
        }
        assert_eq!(curve("chung_ooi_test4"), None);
    }

    /// Every nominal abscissa of the paper finds its own digitised point, and nothing between
    /// two points or outside them finds one: the slack covers the reading error (up to 0.26°,
    /// 0.12 in Ψ, 0.023 in x) and stays unambiguous.
    #[test]
    fn nominal_abscissae_find_their_points_and_nothing_else_does() {
        for c in &CURVES {
            let xs = nominal(c);
            assert_eq!(xs.len(), c.points.len(), "{}", c.name);
            for (x, p) in xs.iter().zip(c.points) {
                assert_eq!(c.at_nominal(*x), Some(p.1), "{} at {x}", c.name);
            }
            for w in xs.windows(2) {
                let mid = 0.5 * (w[0] + w[1]);
                assert_eq!(c.at_nominal(mid), None, "{} at {mid}", c.name);
            }
            let (lo, hi) = c.range();
            assert_eq!(c.at_nominal(hi + (hi - lo)), None, "{}", c.name);
        }
        let t4 = curve("chung_ooi_test4_rebound_spin").unwrap();
        assert_eq!(t4.at_nominal(45.0), None);
        assert_eq!(t4.at_nominal(5.3), Some(TEST4_REBOUND_SPIN[0].1));
    }

    #[test]
    fn interpolation_is_linear_between_points_and_none_outside() {
        let c = curve("chung_ooi_test4_rebound_spin").unwrap();
        let (a, b) = (TEST4_REBOUND_SPIN[8], TEST4_REBOUND_SPIN[9]);
        assert_eq!(c.interpolate(a.0), Some(a.1));
        let mid = c.interpolate(0.5 * (a.0 + b.0)).unwrap();
        assert!((mid - 0.5 * (a.1 + b.1)).abs() < 1e-9, "{mid}");
        assert_eq!(c.interpolate(4.0), None);
        assert_eq!(c.interpolate(86.0), None);
    }

    #[test]
    fn aggregate_error_is_the_share_of_the_reference_missed() {
        let e = aggregate_error(&[(1.1, 1.0), (-1.8, -2.0)]).unwrap();
        assert!((e - 0.1).abs() < 1e-12, "{e}");
        assert_eq!(aggregate_error(&[]), None);
        assert_eq!(aggregate_error(&[(0.3, 0.0)]), None);
    }

    /// Test 4 slides for tan θ > 3.5 μ(1 + e), θ > 32.5° (μ = 0.092, e = 0.98, k = μ(1 + e)):
    /// e_t = 1 − k cot θ, ω′ = −2.5 k V cos θ / R (V = 3.9 m/s, R = 2.5 mm), tan θ′ =
    /// (tan θ − 3.5 k)/e. The digitised points at 35° … 85° meet them within 0.0026 in e_t,
    /// 3.2 rad/s in ω′ (2.4 % at 80°) and 0.51° in θ′; the spins are negative, as demx's.
    #[test]
    fn test4_tends_to_the_sliding_limit() {
        let k = 0.092 * 1.98;
        let sliding = |t: f64| t.to_radians().tan() > 3.5 * k;
        let et = sliding_deviation("chung_ooi_test4_tangential_restitution", sliding, |t| {
            1.0 - k / t.to_radians().tan()
        });
        let w = sliding_deviation("chung_ooi_test4_rebound_spin", sliding, |t| {
            -2.5 * k * 3.9 * t.to_radians().cos() / 2.5e-3
        });
        let th = sliding_deviation("chung_ooi_test4_rebound_angle", sliding, |t| {
            ((t.to_radians().tan() - 3.5 * k) / 0.98)
                .atan()
                .to_degrees()
        });
        for (name, (dev, n)) in [
            ("chung_ooi_test4_tangential_restitution", et),
            ("chung_ooi_test4_rebound_spin", w),
            ("chung_ooi_test4_rebound_angle", th),
        ] {
            assert_eq!(n, 7, "{name}: sliding points");
            let bound = curve(name).unwrap().reading;
            assert!(dev <= bound, "{name}: {dev} from the sliding limit");
        }
    }

    /// Test 5 slides for Ψ > 3.5(1 + e) = 7 (e = 1): Rω′/(μ v_n) = −2.5(1 + e) = −5 and
    /// Ψ′ = Ψ − 7. Steel meets them within 0.0095 and 0.013; FEM's spin within 0.059 (its
    /// sliding plateau sits 0.5–1.2 % above −5).
    #[test]
    fn test5_tends_to_the_sliding_limit() {
        let sliding = |p: f64| p > 7.0;
        let spin = sliding_deviation("chung_ooi_test5_rebound_spin", sliding, |_| -5.0);
        let fem = sliding_deviation("chung_ooi_test5_rebound_spin_fem", sliding, |_| -5.0);
        let slip = sliding_deviation("chung_ooi_test5_rebound_surface_velocity", sliding, |p| {
            p - 7.0
        });
        for (name, (dev, n), points) in [
            ("chung_ooi_test5_rebound_spin", spin, 2),
            ("chung_ooi_test5_rebound_spin_fem", fem, 4),
            ("chung_ooi_test5_rebound_surface_velocity", slip, 2),
        ] {
            assert_eq!(n, points, "{name}: sliding points");
            let bound = curve(name).unwrap().reading;
            assert!(dev <= bound, "{name}: {dev} from the sliding limit");
        }
    }

    /// Whatever the contact law, one tangential impulse J at the contact point sets both
    /// v′_t = v_t − J/m and Rω′ = −2.5 J/m (about n × t), so with e = 1 the contact point leaves
    /// at Ψ′ = Ψ + 1.4 Rω′/(μ v_n). The two steel series, digitised from two figures, satisfy
    /// it within 0.026 over the whole range: the readings and the spin's sign are consistent.
    #[test]
    fn test5_steel_series_are_kinematically_consistent() {
        let spin = curve("chung_ooi_test5_rebound_spin").unwrap();
        let slip = curve("chung_ooi_test5_rebound_surface_velocity").unwrap();
        let mut worst = 0.0_f64;
        let mut n = 0;
        for psi in steel_psi(|p| p < 11.0) {
            let (s, q) = (spin.at_nominal(psi).unwrap(), slip.at_nominal(psi).unwrap());
            worst = worst.max((q - (psi + 1.4 * s)).abs());
            n += 1;
        }
        eprintln!("test 5 steel: Ψ′ − (Ψ + 1.4 Rω′/(μ v_n)) up to {worst:.4} over {n} points");
        assert_eq!(n, 14);
        assert!(worst <= 0.03, "{worst}");
    }

    /// Test 6 slides for x < 1: β = x − 1 with the paper's e = 0.5 in x. The Al-alloy points
    /// meet it within 0.0074.
    #[test]
    fn test6_tends_to_the_sliding_limit() {
        let (dev, n) = sliding_deviation("chung_ooi_test6_beta", |x| x < 1.0, |x| x - 1.0);
        assert_eq!(n, 5);
        assert!(
            dev <= curve("chung_ooi_test6_beta").unwrap().reading,
            "{dev}"
        );
    }

    #[test]
    fn abscissae_and_conversions_follow_the_case() {
        let a = Approach {
            normal_speed: 5.0,
            tangential_speed: 3.0,
            spin: 4.0,
            radius: 0.1,
            friction: 0.3,
            restitution: Some(0.5),
        };
        let theta = Abscissa::IncidenceAngle.of(&a).unwrap();
        assert!((theta - 0.6_f64.atan().to_degrees()).abs() < 1e-12);
        assert!((Abscissa::TangentialSpeedRatio.of(&a).unwrap() - 2.0).abs() < 1e-12);
        let x = Abscissa::SpinRatio.of(&a).unwrap();
        assert!((x - 3.5 * 0.3 * 1.5 * 5.0 / 0.4).abs() < 1e-12);
        let no_e = Approach {
            restitution: None,
            ..a
        };
        assert!(Abscissa::SpinRatio
            .of(&no_e)
            .unwrap_err()
            .contains("restitution"));
        let still = Approach { spin: 0.0, ..a };
        assert!(Abscissa::SpinRatio.of(&still).unwrap_err().contains("spin"));
        let w = Ordinate::ScaledReboundSpin.to_metric(-5.0, &a);
        assert!((w - (-5.0 * 0.3 * 5.0 / 0.1)).abs() < 1e-9);
        let th = Ordinate::ScaledReboundSlip.to_metric(2.0, &a);
        assert!((th - 0.6_f64.atan().to_degrees()).abs() < 1e-12);
        assert_eq!(Ordinate::ReboundSpin.to_metric(-3.0, &a), -3.0);
    }
}
