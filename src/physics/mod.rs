//! The particle model: contact laws and every parameter conversion.

pub mod contact;
pub mod conversions;
pub mod real;
