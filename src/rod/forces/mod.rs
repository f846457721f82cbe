//! External forces on the rod, one effect per file. Each is a
//! [`Stage`](super::stages::Stage) that adds to the world's force buffer
//! (explicit forces) or to its [`DragField`](super::world::DragField)
//! (forces linear in the velocity, integrated implicitly).

pub mod cox;
pub mod damping;
pub mod end_load;
pub mod gravity;

pub use cox::{CoxCoefficients, CoxDrag, CoxForm, DragWeights};
pub use damping::Damping;
pub use end_load::EndLoad;
pub use gravity::Gravity;
