//! Pictures of a flight: a [`MapData`] (what a map shows, built from a
//! readings GeoJSON file, or from a planned flight with
//! [`MapData::of_flight`]) drawn as a plain SVG document by [`svg`], and
//! rasterised to PNG by [`png`].
//!
//! The map keeps the spec's plane: longitude is x, latitude is y, and one
//! degree is the same length both ways, so shapes are as the planner sees
//! them. Every piece of text that comes from data (sensor and building
//! names) is escaped. The SVG is the single drawing; the offline viewer
//! (`view`) embeds the same document. Nothing here writes a file.
//!
//! A fleet day's map ([`DayMap`], [`day_svg`], in `day.rs`) is drawn with
//! the same markers, glyphs, text and plane, over the world's area of any
//! shape, with every sortie in its own colour.

mod day;
mod flight;
mod marks;
mod raster;

pub use day::{
    day_svg, sortie_colour, sortie_dash, DayLayout, DayMap, SortieTrack, SORTIE_COLOURS,
    SORTIE_DASHES,
};
pub use flight::{
    date_from_file_name, layout, map_name, svg, titles, MapData, RenderOptions, DEFAULT_WIDTH,
};
pub use marks::{
    escape, Layout, SensorMark, Symbol, BAND_COLOURS, BUILDING_FILL, LOW_BATTERY_COLOUR,
    NOT_VISITED_COLOUR, PATH_COLOUR,
};
pub use raster::{bundled_bold_font, bundled_font, png, png_with_fonts, Fonts, FAMILY};
