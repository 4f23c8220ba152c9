//! The spring a particle–wall contact starts a step with: its own from the last step, found by
//! the wall and the feature it touches; or, where the particle has just crossed from one mesh
//! feature to its neighbour (a face to the edge it shares, an edge to a vertex), the spring of
//! the feature it left, so that one physical contact keeps one spring as it rolls or slides
//! across a mesh edge (docs/design.md, "Walls": one physical surface gives one contact).

use crate::geometry::walls::WallContact;
use crate::physics::contact::{History, MAX_HISTORY};

/// The tangential spring of one particle–wall contact, by wall and feature.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct WallHistory {
    /// The wall (its index in the case).
    pub wall: u32,
    /// The feature touched ([`WallContact::key`]).
    pub key: u64,
    /// The tangential history (the spring, m, for the total springs).
    pub shear: History,
}

/// The springs one particle had on its walls at the last step, asked for the spring of each
/// contact it has on one wall now.
pub(super) struct EdgeCarry<'a> {
    /// The particle's springs at the last step.
    pub before: &'a [WallHistory],
    /// The wall.
    pub wall: u32,
    /// The particle's contacts with that wall now.
    pub now: &'a [WallContact],
    /// Whether the wall's features are one surface, so that a spring may move between them
    /// ([`crate::geometry::walls::WallBody::carries_springs_across_features`]).
    pub across_features: bool,
}

impl EdgeCarry<'_> {
    /// The spring of the contact on feature `key`: the feature's own from the last step; else,
    /// when the particle touches this wall at one feature only and had exactly one spring on
    /// the wall at a feature it no longer touches, that spring (the contact moved to a
    /// neighbouring feature); else none (a new contact).
    pub fn spring(&self, key: u64) -> History {
        let own = self
            .before
            .iter()
            .find(|h| h.wall == self.wall && h.key == key)
            .map(|h| h.shear);
        own.or_else(|| self.moved_across())
            .unwrap_or([0.0; MAX_HISTORY])
    }

    /// The one spring left behind on a feature the particle no longer touches, when the
    /// particle touches the wall at one feature only.
    fn moved_across(&self) -> Option<History> {
        if !self.across_features || self.now.len() != 1 {
            return None;
        }
        let mut left = self
            .before
            .iter()
            .filter(|h| h.wall == self.wall && !self.now.iter().any(|c| c.key == h.key));
        match (left.next(), left.next()) {
            (Some(h), None) => Some(h.shear),
            _ => None,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::Vec3;

    fn touching(key: u64) -> WallContact {
        WallContact {
            point: Vec3::zeros(),
            normal: Vec3::new(0.0, 0.0, -1.0),
            overlap: 1e-6,
            key,
        }
    }

    fn spring(wall: u32, key: u64, x: f64) -> WallHistory {
        WallHistory {
            wall,
            key,
            shear: first(x),
        }
    }

    /// A history whose first real is `x`.
    fn first(x: f64) -> History {
        let mut h = [0.0; MAX_HISTORY];
        h[0] = x;
        h
    }

    #[test]
    fn a_contact_keeps_its_own_spring() {
        let before = [spring(0, 7, 1.0), spring(0, 8, 2.0)];
        let now = [touching(8)];
        let carry = EdgeCarry {
            before: &before,
            wall: 0,
            now: &now,
            across_features: true,
        };
        assert_eq!(carry.spring(8), first(2.0));
    }

    #[test]
    fn a_contact_that_crossed_an_edge_takes_the_spring_it_left() {
        // Face 7 last step, edge 9 now: the one spring left behind on this wall carries over.
        let before = [spring(0, 7, 1.0), spring(1, 3, 5.0)];
        let now = [touching(9)];
        let carry = EdgeCarry {
            before: &before,
            wall: 0,
            now: &now,
            across_features: true,
        };
        assert_eq!(carry.spring(9), first(1.0));
    }

    #[test]
    fn separate_surfaces_keep_their_springs_apart() {
        // A drum's shell (0) last step, one of its lifters (1) now: a new contact.
        let before = [spring(0, 0, 1.0)];
        let now = [touching(1)];
        let carry = EdgeCarry {
            before: &before,
            wall: 0,
            now: &now,
            across_features: false,
        };
        assert_eq!(carry.spring(1), first(0.0));
    }

    #[test]
    fn nothing_carries_when_it_is_ambiguous_or_new() {
        // Two springs left behind: which one moved is not known.
        let before = [spring(0, 7, 1.0), spring(0, 8, 2.0)];
        let now = [touching(9)];
        let two = EdgeCarry {
            before: &before,
            wall: 0,
            now: &now,
            across_features: true,
        };
        assert_eq!(two.spring(9), first(0.0));
        // Two contacts now (a face and a feature beyond it): neither takes a stranger's spring.
        let before = [spring(0, 7, 1.0)];
        let now = [touching(9), touching(10)];
        let both = EdgeCarry {
            before: &before,
            wall: 0,
            now: &now,
            across_features: true,
        };
        assert_eq!(both.spring(9), first(0.0));
        // A spring on another wall never carries.
        let before = [spring(1, 7, 1.0)];
        let now = [touching(9)];
        let other = EdgeCarry {
            before: &before,
            wall: 0,
            now: &now,
            across_features: true,
        };
        assert_eq!(other.spring(9), first(0.0));
    }
}
