//! Model descriptions of the blade workspace, without any computer algebra:
//! the schema ([`raw`] as written, [`Description`] validated), the expression
//! language ([`expr`]), the file error with its place ([`FileError`]), name
//! suggestions ([`closest`]) and the [`limits`].
//!
//! `codegen` reads descriptions with this crate and derives their equations;
//! the runtime's `blade chain` builds [`raw::RawDescription`]s and writes them
//! with serde; case files and blade files report errors with [`FileError`].
//! The reference of the format is `docs/model-description.md`.
//!
//! ```
//! use blade_schema::{parse_str, Body};
//! let text = r#"
//! [model]
//! name = "arm"
//! rotor_speed = "Omega"
//! [[coordinates]]
//! name = "zeta"
//! [[parameters]]
//! name = "Omega"
//! default = 10.0
//! unit = "rad/s"
//! [[points]]
//! name = "tip"
//! x = "cos(Omega*t + zeta)"
//! y = "sin(Omega*t + zeta)"
//! z = "0"
//! [[masses]]
//! point = "tip"
//! mass = "1"
//! "#;
//! let d = parse_str(std::path::Path::new("arm.toml"), text).unwrap();
//! assert_eq!(d.rotor_speed, Some(0));
//! assert!(matches!(d.body, Body::Points(_)));
//! ```

pub mod aero;
pub mod chain;
pub mod description;
pub mod error;
pub mod expr;
pub mod limits;
pub mod names;
pub mod number;
pub mod raw;
pub mod rotor;
pub mod suggest;
pub mod tree;
pub mod units;

pub use chain::{Chain, FlapAngles, Link, Rotation, Turn};
pub use description::{load, parse_str, validate, Body, Damper, Description, Gravity, Mass, Point, Points, Spring};
pub use names::{Coordinate, Parameter, RESERVED_NAMES};
pub use error::{line_col, FileError, Source};
pub use expr::{Ast, Func};
pub use number::{Fixed, Num};
pub use suggest::{closest, did_you_mean};
pub use rotor::Rotor;
pub use tree::{Hinge, Inertia, Joint, JointKind, JointSpring, Motion, Potential, Tree, TreeBody, GROUND};
