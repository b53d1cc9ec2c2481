//! The figures a command writes, as a paper needs them: `--width`, `--height` and `--dpi`
//! (docs/cli.md, "Figure size"), SVG coordinates finer than a pixel, and the field sources
//! drawn beside the robot.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn run(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_rmcr"))
        .args(args)
        .current_dir(concat!(env!("CARGO_MANIFEST_DIR"), "/../.."))
        .output()
        .expect("run rmcr")
}

fn rmcr(args: &[&str]) -> Output {
    let o = run(args);
    assert!(o.status.success(), "rmcr {}: {}", args.join(" "), String::from_utf8_lossy(&o.stderr));
    o
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("rmcr-figsize-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

/// The root element's attribute `name`.
fn root_attr(svg: &str, name: &str) -> String {
    let doc = roxmltree::Document::parse(svg).expect("well-formed SVG");
    doc.root_element().attribute(name).unwrap_or_else(|| panic!("no {name}")).to_string()
}

fn png_size(path: &Path) -> (u32, u32) {
    let b = std::fs::read(path).unwrap();
    assert_eq!(&b[1..4], b"PNG");
    (u32::from_be_bytes(b[16..20].try_into().unwrap()), u32::from_be_bytes(b[20..24].try_into().unwrap()))
}

fn gif_size(path: &Path) -> (u32, u32) {
    let b = std::fs::read(path).unwrap();
    assert_eq!(&b[0..3], b"GIF");
    (u16::from_le_bytes([b[6], b[7]]) as u32, u16::from_le_bytes([b[8], b[9]]) as u32)
}

/// The numbers of every `points`, `x`, `y`, `cx`, `cy` attribute in a document.
fn coordinates(svg: &str) -> Vec<f64> {
    let doc = roxmltree::Document::parse(svg).unwrap();
    let mut out = Vec::new();
    for n in doc.descendants() {
        for a in ["points", "x", "y", "cx", "cy", "x1", "y1"] {
            if let Some(v) = n.attribute(a) {
                out.extend(v.split([',', ' ']).filter_map(|t| t.parse::<f64>().ok()));
            }
        }
    }
    out
}

/// `--width 89mm --dpi 300`: the SVG is 89 mm wide on the page with the figure's aspect
/// ratio, the PNG 89 mm at 300 dpi (1051 pixels), the GIF too; the natural sizes without.
#[test]
fn width_and_dpi_set_the_page_and_the_pixels() {
    let natural = tmp("natural");
    rmcr(&["simulate", "paper-sequence", "--out", natural.to_str().unwrap()]);
    let svg = std::fs::read_to_string(natural.join("filmstrip.svg")).unwrap();
    assert_eq!(root_attr(&svg, "width"), "1200");
    assert_eq!(root_attr(&svg, "height"), "700");
    assert_eq!(png_size(&natural.join("filmstrip.png")), (1200, 700));
    assert_eq!(gif_size(&natural.join("sequence.gif")), (480, 520));

    let sized = tmp("89mm");
    rmcr(&["simulate", "paper-sequence", "--out", sized.to_str().unwrap(), "--width", "89mm", "--dpi", "300"]);
    let svg = std::fs::read_to_string(sized.join("filmstrip.svg")).unwrap();
    assert_eq!(root_attr(&svg, "width"), "89mm");
    let h: f64 = root_attr(&svg, "height").trim_end_matches("mm").parse().unwrap();
    assert!((h - 89.0 * 700.0 / 1200.0).abs() < 1e-3, "{h}");
    let px = (89.0f64 / 25.4 * 300.0).round() as u32;
    assert_eq!(png_size(&sized.join("filmstrip.png")).0, px);
    assert_eq!(gif_size(&sized.join("sequence.gif")).0, px);
    let (w, h) = png_size(&sized.join("tip-position.png"));
    assert_eq!(w, px);
    assert!((h as f64 - px as f64 * 680.0 / 760.0).abs() <= 1.0, "{w} × {h}");
}

/// Both lengths: the page is exactly that, the figure fitted inside and centred.
#[test]
fn width_and_height_fit_the_figure_inside() {
    let dir = tmp("both");
    let png = dir.join("map.png");
    let svg = dir.join("map.svg");
    rmcr(&[
        "field",
        "map",
        "--field-mt",
        "4",
        "--resolution",
        "9",
        "--png",
        png.to_str().unwrap(),
        "--svg",
        svg.to_str().unwrap(),
        "--width",
        "600",
        "--height",
        "600",
    ]);
    assert_eq!(png_size(&png), (600, 600));
    let doc = std::fs::read_to_string(&svg).unwrap();
    assert_eq!((root_attr(&doc, "width"), root_attr(&doc, "height")), ("600".into(), "600".into()));
    // the 1200 × 600 map at half size, centred: 150 px of white above and below
    assert_eq!(root_attr(&doc, "viewBox"), "0 0 4800 4800");
}

/// The SVG drawn directly (`solve`, the mechanism charts) keeps its viewBox and takes the
/// page size: an exact scaling.
#[test]
fn a_direct_svg_scales_by_its_page_size() {
    let dir = tmp("solve");
    let plain = dir.join("plain.svg");
    let sized = dir.join("sized.svg");
    rmcr(&["solve", "--psi", "MRM-1=-90", "--svg", plain.to_str().unwrap()]);
    rmcr(&["solve", "--psi", "MRM-1=-90", "--svg", sized.to_str().unwrap(), "--width", "3.5in"]);
    let (a, b) = (std::fs::read_to_string(&plain).unwrap(), std::fs::read_to_string(&sized).unwrap());
    assert_eq!(root_attr(&a, "viewBox"), root_attr(&b, "viewBox"));
    assert_eq!(root_attr(&b, "width"), "3.5in");
    let (w, h): (f64, f64) = (root_attr(&a, "width").parse().unwrap(), root_attr(&a, "height").parse().unwrap());
    let hb: f64 = root_attr(&b, "height").trim_end_matches("in").parse().unwrap();
    assert!((hb - 3.5 * h / w).abs() < 2e-3, "{hb}");
    let design = dir.join("design.svg");
    rmcr(&["design", "spring", "--svg", design.to_str().unwrap(), "--height", "80mm"]);
    assert_eq!(root_attr(&std::fs::read_to_string(&design).unwrap(), "height"), "80mm");
}

/// plotters puts every point on a whole backend pixel; the SVG figures are drawn 8 times
/// finer than their CSS pixels, so their coordinates fall on 1/8 pixel (and do use it).
#[test]
fn svg_coordinates_are_finer_than_a_pixel() {
    let dir = tmp("subpixel");
    rmcr(&["simulate", "paper-sequence", "--out", dir.to_str().unwrap()]);
    for name in ["filmstrip", "overlay", "tip-angle", "tip-position"] {
        let svg = std::fs::read_to_string(dir.join(format!("{name}.svg"))).unwrap();
        let w: f64 = root_attr(&svg, "width").parse().unwrap();
        let view: Vec<f64> = root_attr(&svg, "viewBox").split(' ').map(|t| t.parse().unwrap()).collect();
        let k = view[2] / w;
        assert_eq!(k, 8.0, "{name}: viewBox {view:?} for width {w}");
        let c = coordinates(&svg);
        let fractional = c.iter().filter(|v| (*v / k).fract().abs() > 1e-9).count();
        assert!(fractional * 4 > c.len(), "{name}: {fractional} of {} coordinates off the pixel grid", c.len());
        // text in the one font family of every figure
        assert!(!svg.contains("font-family=\"sans-serif\""), "{name}");
    }
}

/// A scenario with a steering magnet draws it, with its name, in the filmstrip and the
/// overlay; the paper's sequence (a uniform field) has no source to draw.
#[test]
fn the_steering_magnet_is_drawn_beside_the_robot() {
    let dir = tmp("magnet");
    rmcr(&["simulate", "examples/scenarios/magnet-steering.toml", "--out", dir.to_str().unwrap()]);
    for name in ["filmstrip", "overlay"] {
        let svg = std::fs::read_to_string(dir.join(format!("{name}.svg"))).unwrap();
        let doc = roxmltree::Document::parse(&svg).unwrap();
        let labelled = doc.descendants().filter(|n| n.has_tag_name("text")).any(|n| n.text() == Some("\nmagnet\n"));
        assert!(labelled, "{name}: no magnet label");
    }
    let plain = tmp("plain");
    rmcr(&["simulate", "paper-sequence", "--out", plain.to_str().unwrap()]);
    assert!(!std::fs::read_to_string(plain.join("filmstrip.svg")).unwrap().contains(">\nmagnet\n<"));
}

#[test]
fn bad_sizes_are_refused_with_the_flag() {
    for (args, says) in [
        (&["--width", "89furlong"][..], "unknown unit 'furlong'"),
        (&["--width", "0.01mm"][..], "out of range"),
        (&["--dpi", "5"][..], "10 ≤ dpi ≤ 2400"),
        (&["--height", "tall"][..], "not a length"),
    ] {
        let mut a = vec!["solve", "--psi", "MRM-1=-90", "--svg", "/nonexistent/x.svg"];
        a.extend_from_slice(args);
        let o = run(&a);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains(args[0]) && err.contains(says), "{args:?}: {err}");
    }
    // a PNG too large to allocate is refused before any drawing
    let dir = tmp("huge");
    let o = run(&[
        "field",
        "map",
        "--field-mt",
        "4",
        "--resolution",
        "5",
        "--png",
        dir.join("m.png").to_str().unwrap(),
        "--width",
        "5000mm",
        "--dpi",
        "2400",
    ]);
    assert_eq!(o.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&o.stderr).contains("lower --dpi"));
}
