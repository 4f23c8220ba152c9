//! Geometry: walls (planes, cylinders, triangle meshes, and the parametric hopper and mill
//! shapes generated as meshes), their motion, and the sphere–surface contact tests. Each shape
//! pair is a small function returning the contact and, for meshes, the feature (face, edge,
//! vertex) it lies on, so that one physical surface gives one contact.

pub mod mesh;
pub mod shapes;
pub mod stl;
pub mod surfaces;
pub mod triangle;
pub mod walls;

/// The vector type of geometry code.
pub type Vec3 = nalgebra::Vector3<f64>;
