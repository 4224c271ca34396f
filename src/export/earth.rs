//! Google Earth KML, written with the `kml` crate (which escapes all text
//! through quick-xml).
//!
//! The document holds four folders:
//! - **Sensors**: one Placemark per sensor of the day (a Point), styled with
//!   its map marker colour (KML colours are `aabbggrr`), named by its
//!   What3Words address;
//! - **Flight**: one Placemark with the flight as a LineString (the start,
//!   then every move's end point) at the mission altitude above ground;
//! - **No-fly zones**: one Placemark per zone, a filled Polygon;
//! - **Confinement area**: one Placemark, an unfilled Polygon (an outline).
//!
//! So a day with N sensors and Z zones has N + 1 + Z + 1 Placemarks, of
//! which N + 1 are the sensors and the flight. A fleet sortie's file is the
//! same with the [`Scope`] of the sortie: the sensors it reads and the
//! zones near it. The whole fleet day ([`render_day`]) has *Sensors*, one
//! folder per sortie, *Depots*, *No-fly zones* and *Area*.

use std::collections::{BTreeSet, HashMap};

use kml::types::{
    AltitudeMode, Coord, Element, Folder, Geometry, Icon, IconStyle, LineString, LineStyle,
    LinearRing, Placemark, Point as KmlPoint, PolyStyle, Polygon, Style,
};
use kml::{Kml, KmlDocument, KmlWriter};
use quick_xml::events::{BytesDecl, Event};

use super::mission::{ExportOptions, Scope};
use crate::dayplan::DayPlan;
use crate::dayplan::Route;
use crate::geometry::Point;
use crate::world::{Reading, World};

/// The KML 2.2 namespace.
pub const KML_NAMESPACE: &str = "http://www.opengis.net/kml/2.2";
/// The icon every sensor marker uses (tinted with the marker colour).
pub const SENSOR_ICON: &str = "https://maps.google.com/mapfiles/kml/shapes/placemark_circle.png";
/// The icon of a depot in the day's KML.
pub const DEPOT_ICON: &str = "https://maps.google.com/mapfiles/kml/shapes/heliport.png";

/// `#rrggbb` → KML `aabbggrr` with the given alpha.
pub fn kml_colour(rgb: &str, alpha: u8) -> String {
    let hex = rgb.trim_start_matches('#');
    let (r, g, b) = (&hex[0..2], &hex[2..4], &hex[4..6]);
    format!("{alpha:02x}{b}{g}{r}")
}

fn text(name: &str, content: String) -> Element {
    Element { name: name.into(), content: Some(content), ..Default::default() }
}

fn coord(p: Point, z: Option<f64>) -> Coord {
    Coord::new(p.x, p.y, z)
}

fn ring(vertices: &[Point]) -> LinearRing {
    let mut coords: Vec<Coord> = vertices.iter().map(|&p| coord(p, None)).collect();
    if let Some(&first) = coords.first() {
        coords.push(first); // KML rings are closed
    }
    LinearRing::from(coords)
}

/// A polygon draped over the terrain.
fn draped(outer: LinearRing) -> Polygon {
    Polygon { tessellate: true, ..Polygon::new(outer, Vec::new()) }
}

/// A Placemark whose `styleUrl` comes before its geometry, as the KML
/// schema orders them.
fn placemark(name: String, description: Option<String>, style: &str, geometry: Geometry) -> Kml {
    Kml::Placemark(Placemark {
        name: Some(name),
        description,
        geometry: Some(geometry),
        children: vec![text("styleUrl", format!("#{style}"))],
        ..Default::default()
    })
}

fn folder(name: &str, elements: Vec<Kml>) -> Kml {
    Kml::Folder(Folder { name: Some(name.into()), elements, ..Default::default() })
}

fn style(id: String) -> Style {
    Style { id: Some(id), ..Default::default() }
}

fn marker_style_id(colour: &str) -> String {
    format!("marker-{}", colour.trim_start_matches('#'))
}

/// Renders the KML document of one flight, with the zones and sensors of
/// `scope`, titled `title`.
pub fn render(
    route: &Route,
    world: &World,
    scope: &Scope,
    title: &str,
    options: &ExportOptions,
) -> Result<Vec<u8>, String> {
    let mut read = vec![false; world.sensors().len()];
    for i in route.legs.iter().filter_map(|l| l.read) {
        if let Some(r) = read.get_mut(i) {
            *r = true;
        }
    }
    let mut elements: Vec<Kml> = vec![
        Kml::Element(text("name", title.to_string())),
        Kml::Element(text(
            "description",
            format!(
                "{} moves from ({}, {}) at {} m above the start; {} of {} sensors read.",
                route.legs.len(),
                route.start.y,
                route.start.x,
                options.altitude_m,
                scope.sensors.iter().filter(|&&i| read[i]).count(),
                scope.sensors.len()
            ),
        )),
    ];

    // Styles: one per marker colour in use, then the flight, zones and area.
    marker_styles(world, &scope.sensors, &read, &mut elements);
    elements.push(Kml::Style(Style {
        line: Some(LineStyle {
            color: kml_colour("#0050ff", 0xff),
            width: 3.0,
            ..Default::default()
        }),
        ..style("flight".into())
    }));
    area_and_zone_styles(&mut elements);
    elements.push(sensors_folder(world, &scope.sensors, &read));

    let line = LineString {
        coords: route.positions().iter().map(|&p| coord(p, Some(options.altitude_m))).collect(),
        altitude_mode: AltitudeMode::RelativeToGround,
        ..Default::default()
    };
    elements.push(folder(
        "Flight",
        vec![placemark(
            format!("Flight ({} moves)", route.legs.len()),
            None,
            "flight",
            Geometry::LineString(line),
        )],
    ));

    zones_and_area(world, &scope.zones, "Confinement area", &mut elements);
    document(elements)
}

fn marker_styles(world: &World, sensors: &[usize], read: &[bool], elements: &mut Vec<Kml>) {
    let colours: BTreeSet<&str> =
        sensors.iter().map(|&i| world.sensors()[i].marker(read[i]).colour()).collect();
    for c in &colours {
        elements.push(Kml::Style(Style {
            icon: Some(IconStyle {
                color: kml_colour(c, 0xff),
                icon: Icon { href: SENSOR_ICON.into(), attrs: HashMap::new() },
                ..Default::default()
            }),
            ..style(marker_style_id(c))
        }));
    }
}

fn area_and_zone_styles(elements: &mut Vec<Kml>) {
    elements.push(Kml::Style(Style {
        line: Some(LineStyle {
            color: kml_colour("#ff0000", 0xff),
            width: 2.0,
            ..Default::default()
        }),
        poly: Some(PolyStyle { color: kml_colour("#ff0000", 0x60), ..Default::default() }),
        ..style("no-fly-zone".into())
    }));
    elements.push(Kml::Style(Style {
        line: Some(LineStyle {
            color: kml_colour("#ffff00", 0xff),
            width: 2.0,
            ..Default::default()
        }),
        poly: Some(PolyStyle { fill: false, outline: true, ..Default::default() }),
        ..style("confinement".into())
    }));
}

fn sensors_folder(world: &World, sensors: &[usize], read: &[bool]) -> Kml {
    let placemarks = sensors
        .iter()
        .map(|&i| {
            let s = &world.sensors()[i];
            let m = s.marker(read[i]);
            let reading = match &s.reading {
                Reading::Value(v) => v.to_string(),
                Reading::Missing(t) => t.clone(),
            };
            let description = format!(
                "{}; reading {reading}; battery {} %; marker {}{}",
                if read[i] { "read" } else { "not visited" },
                s.battery,
                m.colour(),
                m.symbol().map_or(String::new(), |sym| format!(" ({sym})")),
            );
            placemark(
                s.location.clone(),
                Some(description),
                &marker_style_id(m.colour()),
                Geometry::Point(KmlPoint::new(s.position.x, s.position.y, None)),
            )
        })
        .collect();
    folder("Sensors", placemarks)
}

fn zones_and_area(world: &World, zones: &[usize], area_name: &str, elements: &mut Vec<Kml>) {
    let zones = zones
        .iter()
        .map(|&i| {
            let z = &world.zones()[i];
            placemark(
                z.name.clone(),
                Some("no-fly zone".into()),
                "no-fly-zone",
                Geometry::Polygon(draped(ring(z.polygon.vertices()))),
            )
        })
        .collect();
    elements.push(folder("No-fly zones", zones));

    let outline = world.area().outline();
    elements.push(folder(
        area_name,
        vec![placemark(
            area_name.into(),
            Some("the drone must stay strictly inside".into()),
            "confinement",
            Geometry::Polygon(draped(ring(&outline))),
        )],
    ));
}

/// The whole fleet day as one KML document: a folder *Sensors* (every
/// sensor in its marker colour), one folder per sortie (`Sortie K from
/// DEPOT (N moves)`, its route at the mission altitude in the sortie's map
/// colour), *Depots*, *No-fly zones* and *Area*.
pub fn render_day(
    day: &DayPlan,
    world: &World,
    options: &ExportOptions,
) -> Result<Vec<u8>, String> {
    let title = match (world.name(), world.date()) {
        (Some(n), Some(d)) => format!("aqmaps fleet day: {n}, {d}"),
        (Some(n), None) => format!("aqmaps fleet day: {n}"),
        (None, Some(d)) => format!("aqmaps fleet day {d}"),
        (None, None) => "aqmaps fleet day".to_string(),
    };
    let read_by = day.read_by(world.sensors().len());
    let read: Vec<bool> = read_by.iter().map(Option::is_some).collect();
    let mut elements: Vec<Kml> = vec![
        Kml::Element(text("name", title)),
        Kml::Element(text(
            "description",
            format!(
                "{} sorties, {} moves in all, at {} m above their depots; {} of {} sensors read.",
                day.sorties.len(),
                day.total_moves(),
                options.altitude_m,
                read.iter().filter(|&&r| r).count(),
                world.sensors().len()
            ),
        )),
    ];
    let all: Vec<usize> = (0..world.sensors().len()).collect();
    marker_styles(world, &all, &read, &mut elements);
    for (k, colour) in crate::render::SORTIE_COLOURS.iter().enumerate() {
        elements.push(Kml::Style(Style {
            line: Some(LineStyle {
                color: kml_colour(colour, 0xff),
                width: 3.0,
                ..Default::default()
            }),
            ..style(format!("sortie-colour-{k}"))
        }));
    }
    elements.push(Kml::Style(Style {
        icon: Some(IconStyle {
            color: kml_colour("#000000", 0xff),
            icon: Icon { href: DEPOT_ICON.into(), attrs: HashMap::new() },
            ..Default::default()
        }),
        ..style("depot".into())
    }));
    area_and_zone_styles(&mut elements);
    elements.push(sensors_folder(world, &all, &read));
    for s in &day.sorties {
        let depot = &world.depots()[s.depot].name;
        let line = LineString {
            coords: s
                .route
                .positions()
                .iter()
                .map(|&p| coord(p, Some(options.altitude_m)))
                .collect(),
            altitude_mode: AltitudeMode::RelativeToGround,
            ..Default::default()
        };
        let colour = (s.number - 1) % crate::render::SORTIE_COLOURS.len();
        elements.push(folder(
            &format!("Sortie {} from {depot} ({} moves)", s.number, s.moves()),
            vec![placemark(
                format!("Sortie {}", s.number),
                Some(format!(
                    "{} moves from {depot}; reads {} sensors",
                    s.moves(),
                    s.reads().len()
                )),
                &format!("sortie-colour-{colour}"),
                Geometry::LineString(line),
            )],
        ));
    }
    let depots = world
        .depots()
        .iter()
        .map(|d| {
            placemark(
                d.name.clone(),
                Some("depot: sorties take off and land here".into()),
                "depot",
                Geometry::Point(KmlPoint::new(d.position.x, d.position.y, None)),
            )
        })
        .collect();
    elements.push(folder("Depots", depots));
    let zones: Vec<usize> = (0..world.zones().len()).collect();
    zones_and_area(world, &zones, "Area", &mut elements);
    document(elements)
}

fn document(elements: Vec<Kml>) -> Result<Vec<u8>, String> {
    let document = Kml::KmlDocument(KmlDocument {
        attrs: HashMap::from([("xmlns".to_string(), KML_NAMESPACE.to_string())]),
        elements: vec![Kml::Document { attrs: HashMap::new(), elements }],
        ..Default::default()
    });
    let mut bytes = Vec::new();
    let mut xml = quick_xml::Writer::new_with_indent(&mut bytes, b' ', 2);
    xml.write_event(Event::Decl(BytesDecl::new("1.0", Some("UTF-8"), None)))
        .map_err(|e| e.to_string())?;
    KmlWriter::<_, f64>::new(xml).write(&document).map_err(|e| e.to_string())?;
    bytes.push(b'\n');
    Ok(bytes)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn colours_are_alpha_blue_green_red() {
        assert_eq!(kml_colour("#ff8000", 0xff), "ff0080ff");
        assert_eq!(kml_colour("#00ff00", 0x60), "6000ff00");
        assert_eq!(kml_colour("#aaaaaa", 0xff), "ffaaaaaa");
    }
}
