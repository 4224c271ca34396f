//! SVG to PNG through resvg/tiny-skia, with a bundled font so that text
//! shows on a machine without any system font.
//!
//! The font database is built once per process: the bundled "Aqmaps Sans"
//! (a small subset of DejaVu Sans, see `fonts/LICENSE`) first, then the
//! system's fonts as a fallback for characters the subset lacks.

use std::sync::{Arc, OnceLock};

use resvg::tiny_skia;
use resvg::usvg::{self, fontdb};

use crate::error::Error;

/// The bundled regular face.
const REGULAR: &[u8] = include_bytes!("fonts/AqmapsSans.ttf");
/// The bundled bold face.
const BOLD: &[u8] = include_bytes!("fonts/AqmapsSans-Bold.ttf");
/// The bundled family's name.
pub const FAMILY: &str = "Aqmaps Sans";

/// Which fonts text may use.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Fonts {
    /// The bundled font, and system fonts for characters it lacks.
    BundledAndSystem,
    /// Only the bundled font (what a machine without fonts gets).
    BundledOnly,
}

fn database(fonts: Fonts) -> Arc<fontdb::Database> {
    static WITH_SYSTEM: OnceLock<Arc<fontdb::Database>> = OnceLock::new();
    static BUNDLED: OnceLock<Arc<fontdb::Database>> = OnceLock::new();
    let build = |system: bool| {
        let mut db = fontdb::Database::new();
        db.load_font_data(REGULAR.to_vec());
        db.load_font_data(BOLD.to_vec());
        if system {
            db.load_system_fonts();
        }
        db.set_sans_serif_family(FAMILY);
        Arc::new(db)
    };
    match fonts {
        Fonts::BundledAndSystem => WITH_SYSTEM.get_or_init(|| build(true)).clone(),
        Fonts::BundledOnly => BUNDLED.get_or_init(|| build(false)).clone(),
    }
}

/// The bundled regular font file (the viewer embeds it).
pub fn bundled_font() -> &'static [u8] {
    REGULAR
}

/// The bundled bold font file.
pub fn bundled_bold_font() -> &'static [u8] {
    BOLD
}

/// Rasterises `svg` to a PNG `width_px` wide (the height follows the
/// document's aspect ratio), using the bundled font and system fonts.
pub fn png(svg: &str, width_px: u32) -> Result<Vec<u8>, Error> {
    png_with_fonts(svg, width_px, Fonts::BundledAndSystem)
}

/// [`png`] with a choice of fonts.
pub fn png_with_fonts(svg: &str, width_px: u32, fonts: Fonts) -> Result<Vec<u8>, Error> {
    if !(16..=16384).contains(&width_px) {
        return Err(Error::Usage(format!(
            "a picture width of {width_px} px is not supported (16 to 16384)"
        )));
    }
    let opt = usvg::Options {
        font_family: FAMILY.to_string(),
        fontdb: database(fonts),
        ..usvg::Options::default()
    };
    let fail = |reason: String| Error::BadData { location: "map SVG".into(), reason };
    let tree = usvg::Tree::from_str(svg, &opt).map_err(|e| fail(e.to_string()))?;
    let size = tree.size();
    let scale = width_px as f32 / size.width();
    let height = (size.height() * scale).ceil().max(1.0) as u32;
    let mut pixmap = tiny_skia::Pixmap::new(width_px, height)
        .ok_or_else(|| fail(format!("cannot allocate a {width_px}×{height} picture")))?;
    pixmap.fill(tiny_skia::Color::WHITE);
    resvg::render(&tree, tiny_skia::Transform::from_scale(scale, scale), &mut pixmap.as_mut());
    pixmap.encode_png().map_err(|e| fail(format!("PNG encoding failed: {e}")))
}
