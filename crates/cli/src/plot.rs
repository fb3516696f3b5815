//! SVG figures of a finished run.
