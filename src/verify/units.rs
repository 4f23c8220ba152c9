//! The unit of every metric a suite can compare, for the reports' tables and plot axes: a number
//! without its unit is the first thing a newcomer misreads (is a contact time of 0.001 in s or
//! in steps?).

/// A metric's unit as the reports print it: an SI symbol, or a word where the number has none.
/// `None` for a metric this table does not know (the reports then say "unit unknown").
///
/// `metric` is a check's dotted path (`impact.contact_time`); a map compared as an L1 distance
/// arrives as `mill.occupancy (L1 distance)` and is a share of the reference's charge.
pub fn of(metric: &str) -> Option<&'static str> {
    let path = metric.split(" (").next().unwrap_or(metric);
    let unit = match path {
        "impact.restitution_normal"
        | "impact.restitution_tangential"
        | "impact.restitution_contact_point"
        | "hopper.discharge_r2"
        | "mill.froude"
        | "mill.bed_solid_fraction"
        | "mill.revolutions" => "dimensionless",
        "mill.occupancy" => "L1 distance, a share of the reference's charge",
        "mill.frames_averaged" => "frames",
        "impact.contact_time"
        | "hopper.window_start_s"
        | "hopper.window_end_s"
        | "mill.window_start_s"
        | "mill.window_end_s" => "s",
        "impact.rebound_angle_deg"
        | "mill.shoulder_angle_deg"
        | "mill.toe_angle_deg"
        | "mill.com_angle_deg"
        | "mill.dynamic_repose_deg" => "°",
        "impact.spin_after" => "rad/s",
        "impact.max_overlap" | "mill.com_radius_m" => "m",
        "impact.max_force" => "N",
        "impact.impact_speed_normal" | "impact.impact_speed_tangential" => "m/s",
        "hopper.discharge_rate_kg_s" => "kg/s",
        "hopper.bulk_density" => "kg/m³",
        "hopper.discharged_mass_kg" => "kg",
        "mill.power_w" | "mill.dissipation_w" => "W",
        "mill.torque_nm" => "N·m",
        _ => return None,
    };
    Some(unit)
}

/// The unit for a table cell.
pub fn cell(metric: &str) -> &'static str {
    of(metric).unwrap_or("unit unknown")
}

/// A plot axis for a metric: its path, then its unit where it has one (`impact.contact_time, s`).
pub fn axis(metric: &str) -> String {
    match of(metric) {
        Some("dimensionless") => format!("{metric} (dimensionless)"),
        Some(u) if u.starts_with("L1") => format!("{metric}: {u}"),
        Some(u) => format!("{metric}, {u}"),
        None => metric.to_string(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every metric a committed suite compares has a unit.
    #[test]
    fn every_suite_metric_has_a_unit() {
        let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("verification");
        let mut seen = 0;
        for f in std::fs::read_dir(&dir).unwrap() {
            let path = f.unwrap().path();
            if path.extension().is_none_or(|e| e != "toml") {
                continue;
            }
            let text = std::fs::read_to_string(&path).unwrap();
            for line in text.lines().filter(|l| l.starts_with("metric = ")) {
                let metric = line.trim_start_matches("metric = ").trim_matches('"');
                assert!(
                    of(metric).is_some(),
                    "{}: {metric} has no unit",
                    path.display()
                );
                seen += 1;
            }
        }
        assert!(seen > 10, "only {seen} metrics found under verification/");
    }

    #[test]
    fn axes_carry_the_unit() {
        assert_eq!(axis("impact.contact_time"), "impact.contact_time, s");
        assert_eq!(
            axis("impact.restitution_normal"),
            "impact.restitution_normal (dimensionless)"
        );
        assert_eq!(
            cell("mill.occupancy (L1 distance)"),
            of("mill.occupancy").unwrap()
        );
    }
}
