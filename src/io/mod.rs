//! Reading and writing: exact numbers, the scene format, the shadow format
//! and SVG pictures (docs/formats.md), and the XML escape they share.

pub mod files;
pub(crate) mod json;
pub mod number;
pub mod output;
pub mod pretty;
pub mod regions;
pub mod report;
pub mod scene;
pub mod shadows;
pub mod svg;
pub mod xml;
