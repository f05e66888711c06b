//! The charts as SVG documents (plotters' `SVGBackend`, what the page's SVG export draws into,
//! `src/web/target.rs`): well-formed XML of the size asked, on a white background, with the
//! title, the axis descriptions with their units and the legend entries as text. The SVGs are
//! written under `$CARGO_TARGET_TMPDIR/plot-artifacts/` for a look by eye.

mod plot_common;

use platoon_lab::analysis::ExpCurve;
use platoon_lab::plot::*;
use plot_common::artifact;
use plotters::prelude::*;

/// An element of a parsed document: its name, attributes and text (entities decoded).
#[derive(Debug)]
struct Element {
    name: String,
    attrs: Vec<(String, String)>,
    text: String,
}

impl Element {
    fn attr(&self, name: &str) -> Option<&str> {
        self.attrs
            .iter()
            .find(|(n, _)| n == name)
            .map(|(_, v)| v.as_str())
    }
}

/// Decodes the five XML entities and character references of `s`; an `&` that starts none of
/// them is an error (well-formed XML escapes it).
fn decode(s: &str) -> Result<String, String> {
    let mut out = String::new();
    let mut rest = s;
    while let Some(i) = rest.find('&') {
        out.push_str(&rest[..i]);
        let end = rest[i..]
            .find(';')
            .ok_or_else(|| format!("unterminated entity in {s:?}"))?;
        let entity = &rest[i + 1..i + end];
        out.push(match entity {
            "amp" => '&',
            "lt" => '<',
            "gt" => '>',
            "quot" => '"',
            "apos" => '\'',
            _ => {
                let code = entity
                    .strip_prefix("#x")
                    .map(|h| u32::from_str_radix(h, 16))
                    .or_else(|| entity.strip_prefix('#').map(str::parse))
                    .ok_or_else(|| format!("unknown entity &{entity};"))?
                    .map_err(|_| format!("bad character reference &{entity};"))?;
                char::from_u32(code).ok_or_else(|| format!("no character &{entity};"))?
            }
        });
        rest = &rest[i + end + 1..];
    }
    out.push_str(rest);
    Ok(out)
}

/// Parses `doc` as the XML plotters writes (elements, attributes, text; no DTD, CDATA or
/// processing instructions besides an `<?xml …?>` declaration): every tag closed in order,
/// attributes quoted, `<` and `&` escaped in text, one root. Returns the elements in document
/// order, or what is not well-formed.
fn parse_xml(doc: &str) -> Result<Vec<Element>, String> {
    let mut elements: Vec<Element> = Vec::new();
    let mut open: Vec<usize> = Vec::new();
    let mut roots = 0;
    let mut rest = doc.trim_start();
    if rest.starts_with("<?xml") {
        rest = &rest[rest.find("?>").ok_or("unterminated declaration")? + 2..];
    }
    while !rest.is_empty() {
        let lt = rest.find('<').unwrap_or(rest.len());
        let text = decode(&rest[..lt])?;
        match open.last() {
            Some(&i) => elements[i].text.push_str(&text),
            None if !text.trim().is_empty() => {
                return Err(format!("text outside the root: {text:?}"))
            }
            None => {}
        }
        rest = &rest[lt..];
        if rest.is_empty() {
            break;
        }
        let gt = rest.find('>').ok_or("unterminated tag")?;
        let tag = &rest[1..gt];
        rest = &rest[gt + 1..];
        if let Some(name) = tag.strip_prefix('/') {
            let i = open
                .pop()
                .ok_or_else(|| format!("</{name}> closes nothing"))?;
            if elements[i].name != name.trim() {
                return Err(format!("</{name}> closes <{}>", elements[i].name));
            }
            continue;
        }
        if tag.starts_with("!--") {
            continue;
        }
        let (tag, empty) = match tag.strip_suffix('/') {
            Some(t) => (t, true),
            None => (tag, false),
        };
        let mut parts = tag.trim();
        let name_end = parts.find(char::is_whitespace).unwrap_or(parts.len());
        let name = &parts[..name_end];
        if name.is_empty()
            || !name
                .chars()
                .all(|c| c.is_alphanumeric() || "-_:.".contains(c))
        {
            return Err(format!("bad element name in <{tag}>"));
        }
        parts = parts[name_end..].trim_start();
        let mut attrs = Vec::new();
        while !parts.is_empty() {
            let eq = parts
                .find('=')
                .ok_or_else(|| format!("attribute without value in <{tag}>"))?;
            let attr = parts[..eq].trim();
            let value = parts[eq + 1..].trim_start();
            let quote = value.chars().next().filter(|&q| q == '"' || q == '\'');
            let quote = quote.ok_or_else(|| format!("unquoted attribute {attr} in <{tag}>"))?;
            let close = value[1..]
                .find(quote)
                .ok_or_else(|| format!("unterminated attribute {attr} in <{tag}>"))?;
            if attrs.iter().any(|(a, _): &(String, String)| a == attr) {
                return Err(format!("attribute {attr} twice in <{tag}>"));
            }
            attrs.push((attr.to_string(), decode(&value[1..1 + close])?));
            parts = value[close + 2..].trim_start();
        }
        if open.is_empty() {
            roots += 1;
        }
        elements.push(Element {
            name: name.to_string(),
            attrs,
            text: String::new(),
        });
        if !empty {
            open.push(elements.len() - 1);
        }
    }
    if let Some(&i) = open.last() {
        return Err(format!("<{}> is never closed", elements[i].name));
    }
    if roots != 1 {
        return Err(format!("{roots} root elements"));
    }
    Ok(elements)
}

/// Draws `draw` into an SVG document of `size` px, written as artefact `name`.
fn svg_of(
    name: &str,
    size: (u32, u32),
    draw: impl FnOnce(&DrawingArea<SVGBackend, plotters::coord::Shift>) -> Result<(), PlotError>,
) -> String {
    register_bundled_font().expect("font");
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, size).into_drawing_area();
        draw(&root).expect("drawn");
        root.present().expect("present");
    }
    std::fs::write(artifact(name), &svg).expect("write svg");
    svg
}

fn paper_fit(k: f64) -> f64 {
    -10.4 * (-k / 94.29f64).exp() + 10.56
}

#[test]
fn a_std_plot_as_svg_is_well_formed_with_labelled_axes_and_its_legend() {
    let model: Vec<f64> = (1..=95).map(|k| paper_fit(k as f64) * 0.9).collect();
    let sd: Vec<f64> = model.iter().map(|m| 0.1 * m).collect();
    let other: Vec<f64> = (1..=95).map(|k| 0.05 * k as f64).collect();
    let mut first = StdSeries::new("2D-IDM (20 seeds)", &model);
    first.sd = Some(&sd);
    first.fit = Some(ExpCurve {
        a: -9.4,
        x0: 94.0,
        y0: 9.5,
    });
    let series = [first, StdSeries::new("OVM", &other)];
    let mut plot = StdPlot::new(&series);
    plot.title = Some("Std of speed: every panel");
    let svg = svg_of("std_640x300.svg", (640, 300), |a| {
        draw_std_curves(a, &plot, &PlotStyle::default()).map(|_| ())
    });
    let doc = parse_xml(&svg).unwrap_or_else(|e| panic!("not well-formed: {e}"));
    let root = &doc[0];
    assert_eq!(root.name, "svg");
    assert_eq!(root.attr("width"), Some("640"));
    assert_eq!(root.attr("height"), Some("300"));
    assert_eq!(root.attr("xmlns"), Some("http://www.w3.org/2000/svg"));
    // The background: a white rectangle over the whole document, first.
    let bg = &doc[1];
    assert_eq!(bg.name, "rect");
    assert_eq!(
        (bg.attr("width"), bg.attr("height"), bg.attr("fill")),
        (Some("640"), Some("300"), Some("#FFFFFF"))
    );
    let texts: Vec<&str> = doc
        .iter()
        .filter(|e| e.name == "text")
        .map(|e| e.text.trim())
        .collect();
    for want in [
        "Std of speed: every panel",
        "Car number (1 = platoon leader)",
        "Std of speed (m/s)",
        "2D-IDM (20 seeds)",
        "OVM",
        "mean ± s.d. over seeds",
        "exponential fit",
        "field (paper fit)",
    ] {
        assert!(texts.contains(&want), "no text {want:?} in {texts:?}");
    }
    // Every text in sans-serif; the curves as lines.
    assert!(doc
        .iter()
        .filter(|e| e.name == "text")
        .all(|e| e.attr("font-family") == Some("sans-serif")));
    assert!(doc.iter().any(|e| e.name == "polyline"));
}

#[test]
fn a_label_with_markup_characters_stays_text() {
    let mean: Vec<f64> = (1..=20).map(|k| 0.1 * k as f64).collect();
    let series = [StdSeries::new("a < b & \"c\" > d", &mean)];
    let plot = StdPlot::new(&series);
    let svg = svg_of("std_markup_label.svg", (500, 300), |a| {
        draw_std_curves(a, &plot, &PlotStyle::default()).map(|_| ())
    });
    let doc = parse_xml(&svg).unwrap_or_else(|e| panic!("not well-formed: {e}"));
    assert!(doc
        .iter()
        .any(|e| e.name == "text" && e.text.trim() == "a < b & \"c\" > d"));
}

#[test]
fn the_well_formedness_check_refuses_broken_documents() {
    let good = r#"<svg width="1" height="1"><text x="0">a &amp; b</text><rect x="0"/></svg>"#;
    let doc = parse_xml(good).expect("well-formed");
    assert_eq!(doc[1].text, "a & b");
    for bad in [
        r#"<svg><text>a</svg>"#,
        r#"<svg><text>a</text>"#,
        r#"<svg></svg><svg></svg>"#,
        r#"<svg><text>a & b</text></svg>"#,
        r#"<svg width=1></svg>"#,
        r#"<svg width="1></svg>"#,
        r#"<svg><rect x="1" x="2"/></svg>"#,
        r#"</svg>"#,
    ] {
        assert!(parse_xml(bad).is_err(), "{bad} passed");
    }
}

/// A heatmap names its empty cells as its caller calls them: a map's "no value" (its runs
/// failed), a histogram's "no sample" (nothing fell in the cell).
#[test]
fn a_heatmap_legend_names_empty_cells_by_what_they_are() {
    let values = [0.5, f64::NAN, 0.2, 0.1];
    let axis = |name| GridAxis {
        name,
        unit: "m",
        values: &[1.0, 2.0],
    };
    for (label, want) in [(None, "no value"), (Some("no sample"), "no sample")] {
        let svg = svg_of("heatmap-empty.svg", (480, 360), |root| {
            let mut p = HeatmapPlot::new(axis("x"), axis("y"), &values);
            if let Some(l) = label {
                p.empty_label = l;
            }
            draw_heatmap(root, &p, &PlotStyle::default()).map(|_| ())
        });
        assert!(svg.contains(want), "{want} missing");
        assert_eq!(svg.contains("no value"), want == "no value");
    }
}
