//! A deep packing built from a settled one: the layer copied upward (against gravity) a number
//! of times, each copy resting a gap above the one below. A bed too deep to pour and settle in
//! one go (`demx bench --layers`: hundreds of thousands of spheres falling metres) is built
//! this way from a layer that settles in seconds, and then settles again from the short drop
//! of each copy onto the one below.

use crate::particles::InitialSphere;

/// A stack of `layers` copies of the packing `layer` along −`gravity`: copy k (k = 0 the layer
/// itself) raised by k·H, H the layer's extent along the vertical (the highest sphere's top
/// less the lowest one's bottom), so that every sphere of a copy lies above every sphere of the
/// copy below and none overlaps. Copy k's spheres keep everything but their position and their
/// id, which becomes `id + k·span`, `span` the layer's largest id ([`layer_id`] gives it back).
/// Returns the stack and H.
pub fn stack(
    layer: &[InitialSphere],
    layers: usize,
    gravity: [f64; 3],
) -> Result<(Vec<InitialSphere>, f64), String> {
    let Some(up) = super::up(gravity) else {
        return Err("a stack of layers needs gravity to say which way is up".into());
    };
    if layer.is_empty() {
        return Err("a stack of layers needs a layer with spheres".into());
    }
    let height =
        |s: &InitialSphere| s.position[0] * up[0] + s.position[1] * up[1] + s.position[2] * up[2];
    let top = layer
        .iter()
        .map(|s| height(s) + s.radius)
        .fold(f64::NEG_INFINITY, f64::max);
    let bottom = layer
        .iter()
        .map(|s| height(s) - s.radius)
        .fold(f64::INFINITY, f64::min);
    let rise = top - bottom;
    let span = layer.iter().map(|s| s.id).max().unwrap_or(0);
    let mut out = Vec::with_capacity(layer.len() * layers);
    for k in 0..layers as u64 {
        let lift = k as f64 * rise;
        let id_of = |id: u64| {
            k.checked_mul(span)
                .and_then(|o| o.checked_add(id))
                .ok_or_else(|| format!("copy {k} of id {id} overflows a 64-bit id"))
        };
        for s in layer {
            let mut c = s.clone();
            c.id = id_of(s.id)?;
            for (x, u) in c.position.iter_mut().zip(up) {
                *x += lift * u;
            }
            out.push(c);
        }
    }
    Ok((out, rise))
}

/// The id in the layer of a sphere of the stack ([`stack`]), `span` the layer's largest id.
pub fn layer_id(id: u64, span: u64) -> u64 {
    (id - 1) % span + 1
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sphere(id: u64, z: f64, r: f64) -> InitialSphere {
        InitialSphere {
            id,
            material: 1,
            radius: r,
            position: [0.1 * id as f64, 0.0, z],
            velocity: [0.0, 0.0, -1e-3],
            spin: [0.0; 3],
        }
    }

    #[test]
    fn copies_rise_by_the_layers_extent_and_never_overlap_the_one_below() {
        let layer = vec![sphere(3, 0.002, 0.002), sphere(7, 0.010, 0.003)];
        let (s, rise) = stack(&layer, 3, [0.0, 0.0, -9.81]).unwrap();
        // From the lowest bottom (0) to the highest top (0.013).
        assert!((rise - 0.013).abs() < 1e-15, "{rise}");
        assert_eq!(s.len(), 6);
        let ids: Vec<u64> = s.iter().map(|s| s.id).collect();
        assert_eq!(ids, [3, 7, 10, 14, 17, 21]);
        for (k, c) in s.chunks(2).enumerate() {
            for (a, b) in c.iter().zip(&layer) {
                assert_eq!(a.position[2], b.position[2] + k as f64 * rise);
                assert_eq!(a.position[0], b.position[0]);
                assert_eq!(
                    (a.radius, a.material, a.velocity),
                    (b.radius, b.material, b.velocity)
                );
                assert_eq!(layer_id(a.id, 7), b.id);
            }
        }
        // Every sphere of copy 1 lies wholly above every sphere of copy 0.
        let top0 = s[..2]
            .iter()
            .map(|s| s.position[2] + s.radius)
            .fold(0.0, f64::max);
        let bottom1 = s[2..4]
            .iter()
            .map(|s| s.position[2] - s.radius)
            .fold(f64::INFINITY, f64::min);
        assert!(bottom1 >= top0 - 1e-15, "{bottom1} < {top0}");
    }

    #[test]
    fn up_is_against_gravity_and_no_gravity_is_refused() {
        let layer = vec![sphere(1, 0.0, 0.5)];
        let (s, rise) = stack(&layer, 2, [9.81, 0.0, 0.0]).unwrap();
        assert_eq!(rise, 1.0);
        assert_eq!(s[1].position[0], s[0].position[0] - 1.0);
        let e = stack(&layer, 2, [0.0; 3]).unwrap_err();
        assert!(e.contains("gravity"), "{e}");
        assert!(stack(&[], 2, [0.0, 0.0, -1.0])
            .unwrap_err()
            .contains("spheres"));
    }
}
