//! Distances between convex link geometries, for collision-avoidance constraints between entities.
//!
//! For two convex geometries `A` and `B` placed in the world, [`distance`] returns a [`Proximity`]: the signed
//! distance
//!
//! ```text
//! d(A, B) =  min_{a ∈ A, b ∈ B} ‖b − a‖                      when A ∩ B = ∅,
//! d(A, B) = −min { ‖t‖ : (A) ∩ (B + t) has no interior }     when they overlap (penetration depth),
//! ```
//!
//! the witness points `a ∈ ∂A`, `b ∈ ∂B` with `b − a = d n`, and the unit normal `n` from A to B. A collision
//! velocity damper (Tasks' `CollisionConstr`) uses them as `ḋ = nᵀ (J_b − J_a) v` with the point Jacobians of
//! the witness points.
//!
//! Shapes ([`Shape`]): spheres, capsules, boxes ([`Geometry::cuboid`]) and convex hulls, each with a placement in
//! its link frame. Every shape is a convex core (point, segment, box, polyhedron) inflated by a radius, and
//! `d(A ⊕ r_a, B ⊕ r_b) = d(A, B) − r_a − r_b` for convex cores, apart or penetrating. Sphere and capsule pairs
//! use a closed-form segment–segment distance; pairs with a box or a hull use GJK from parry3d-f64 on the
//! cores when apart, and the separating-axis theorem when they overlap (exact for polytope cores: the faces'
//! normals and the edges' cross products; ADR 0025 says why not EPA). parry's types never appear in this
//! crate's API: the conversions from and to `mrqp-spatial` live in one private module.
//!
//! For the controller: one [`CollisionModel`] per entity (geometries per link, built at setup) and one
//! [`CollisionData`] holding the pairs to evaluate (robot vs human links), their preallocated results and the
//! query workspace; [`CollisionData::compute`] takes the link placements of the tick and does not allocate.
//!
//! Inputs are checked before they reach parry: non-finite or non-rigid placements, coordinates beyond
//! [`MAX_COORDINATE`], negative or NaN radii are [`CollisionError`]s, and a panic inside parry is caught and
//! reported as [`CollisionError::QueryFailed`].

#![forbid(unsafe_code)]

mod bridge;
mod distance;
mod error;
mod geometry;
mod model;

pub use distance::{DistanceWorkspace, Proximity, distance, distance_with};
pub use error::CollisionError;
pub use geometry::{Geometry, MAX_COORDINATE, Shape, check_placement};
pub use model::{CollisionData, CollisionModel, CollisionPair, GeometryRef, LinkGeometry};
