//! Compacting plotters' SVG output.
//!
//! plotters writes one element per line, a dashed series as one element per
//! dash, and every `<polyline>` with absolute integer coordinates. The
//! chart layer draws dashed series as one solid polyline preceded by a
//! marker `<text>` whose content is [`DASH_MARKER`] and the dash pattern;
//! [`compact`] removes the marker and gives the next polyline a
//! `stroke-dasharray`, rewrites every polyline as a `<path>` with relative
//! coordinates (`M x y l dx dy ...`, repeated pixels dropped) and drops
//! default `opacity="1"` attributes; a run of `<line>`s of one style (the
//! grid) becomes one `<path>`. The picture is unchanged.

use std::fmt::Write as _;

/// Content prefix of the marker text that stands for a finished path: what
/// follows it is the path's index in the list given to [`compact`].
pub(crate) const PATH_MARKER: &str = "cyclic-path:";

/// Content prefix of the marker text that asks for a dashed next polyline;
/// what follows it is the `stroke-dasharray` value, e.g. `7 5`.
pub(crate) const DASH_MARKER: &str = "cyclic-dash:";

/// `svg` with dash markers applied, polylines as relative paths and default
/// opacities dropped. Lines it does not recognise pass unchanged.
pub(crate) fn compact(svg: &str, paths: &[String]) -> String {
    let lines: Vec<&str> = svg.lines().collect();
    let mut out = String::with_capacity(svg.len() / 2);
    let mut dash: Option<&str> = None;
    let mut i = 0;
    while i < lines.len() {
        let line = lines[i];
        if line.starts_with("<text")
            && let Some(index) = lines.get(i + 1).and_then(|l| l.strip_prefix(PATH_MARKER))
            && lines.get(i + 2).is_some_and(|l| l.trim() == "</text>")
        {
            if let Some(path) = index
                .trim()
                .parse::<usize>()
                .ok()
                .and_then(|k| paths.get(k))
            {
                out.push_str(path);
                out.push('\n');
            }
            i += 3;
            continue;
        }
        if line.starts_with("<text")
            && let Some(pattern) = lines.get(i + 1).and_then(|l| l.strip_prefix(DASH_MARKER))
            && lines.get(i + 2).is_some_and(|l| l.trim() == "</text>")
        {
            dash = Some(pattern.trim());
            i += 3;
            continue;
        }
        if let Some((style, _)) = line_parts(line) {
            // A run of `<line>`s of one style (a grid) becomes one path.
            let mut d = String::new();
            while let Some((s, seg)) = lines.get(i).and_then(|l| line_parts(l)) {
                if s != style {
                    break;
                }
                d.push_str(&seg);
                i += 1;
            }
            let _ = writeln!(out, "<path fill=\"none\"{style} d=\"{d}\"/>");
            continue;
        }
        let line = line.replace(" opacity=\"1\"", "");
        if line.starts_with("<polyline ")
            && let Some(path) = polyline_to_path(&line, dash.take())
        {
            out.push_str(&path);
        } else {
            out.push_str(&line);
        }
        out.push('\n');
        i += 1;
    }
    out
}

/// The value of attribute `name` in one element's text.
fn attr<'a>(element: &'a str, name: &str) -> Option<&'a str> {
    let key = format!(" {name}=\"");
    let start = element.find(&key)? + key.len();
    let len = element[start..].find('"')?;
    Some(&element[start..start + len])
}

/// A `<line opacity=.. stroke=.. stroke-width=.. x1=.. y1=.. x2=.. y2=../>`
/// as its style attributes (default opacity dropped) and its path segment
/// (`M x1 y1` then `V y2`, `H x2` or `L x2 y2`); `None` for anything else.
fn line_parts(element: &str) -> Option<(String, String)> {
    if !element.starts_with("<line ") || element.matches("=\"").count() != 7 {
        return None;
    }
    let mut style = String::new();
    for name in ["opacity", "stroke", "stroke-width"] {
        let v = attr(element, name)?;
        if !(name == "opacity" && v == "1") {
            let _ = write!(style, " {name}=\"{v}\"");
        }
    }
    let mut c = [0_i64; 4];
    for (k, name) in ["x1", "y1", "x2", "y2"].iter().enumerate() {
        c[k] = attr(element, name)?.parse().ok()?;
    }
    let [x1, y1, x2, y2] = c;
    let seg = if x1 == x2 {
        format!("M{x1} {y1}V{y2}")
    } else if y1 == y2 {
        format!("M{x1} {y1}H{x2}")
    } else {
        format!("M{x1} {y1}L{x2} {y2}")
    };
    Some((style, seg))
}

/// `<polyline fill="none" stroke=.. stroke-width=.. points="x,y ..."/>` as
/// `<path fill="none" stroke=.. stroke-width=.. d="M.. l.."/>`; `None` if it
/// has other attributes or non-integer points (left as it is).
fn polyline_to_path(element: &str, dash: Option<&str>) -> Option<String> {
    let known = ["fill", "opacity", "stroke", "stroke-width", "points"];
    let attributes = element.matches("=\"").count();
    let present = known.iter().filter(|k| attr(element, k).is_some()).count();
    if attributes != present || attr(element, "fill") != Some("none") {
        return None;
    }
    let mut points = Vec::new();
    for pair in attr(element, "points")?.split_whitespace() {
        let (x, y) = pair.split_once(',')?;
        points.push((x.parse::<i64>().ok()?, y.parse::<i64>().ok()?));
    }
    let (&(x0, y0), rest) = points.split_first()?;
    let mut d = format!("M{x0} {y0}");
    let (mut px, mut py) = (x0, y0);
    let mut first = true;
    for &(x, y) in rest {
        let (dx, dy) = (x - px, y - py);
        if dx == 0 && dy == 0 {
            continue;
        }
        if first {
            d.push('l');
            first = false;
        } else if dx >= 0 {
            d.push(' ');
        }
        let _ = write!(d, "{dx}");
        if dy >= 0 {
            d.push(' ');
        }
        let _ = write!(d, "{dy}");
        (px, py) = (x, y);
    }
    let mut path = String::from("<path fill=\"none\"");
    for name in ["opacity", "stroke", "stroke-width"] {
        if let Some(v) = attr(element, name) {
            let _ = write!(path, " {name}=\"{v}\"");
        }
    }
    if let Some(pattern) = dash {
        let _ = write!(path, " stroke-dasharray=\"{pattern}\"");
    }
    let _ = write!(path, " d=\"{d}\"/>");
    Some(path)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn polylines_become_relative_paths_and_markers_dash_the_next_one() {
        let svg = "<svg width=\"10\" height=\"10\">\n\
<rect x=\"0\" y=\"0\" width=\"10\" height=\"10\" opacity=\"1\" fill=\"#FFFFFF\" stroke=\"none\"/>\n\
<text x=\"1\" y=\"1\" font-size=\"1\">\ncyclic-dash:7 5\n</text>\n\
<polyline fill=\"none\" opacity=\"1\" stroke=\"#1F77B4\" stroke-width=\"1\" points=\"92,245 93,244 93,244 95,250 90,250 \"/>\n\
<polyline fill=\"none\" opacity=\"0.5\" stroke=\"#000000\" stroke-width=\"2\" points=\"1,2 -3,-4 \"/>\n\
<text x=\"5\" y=\"5\">\nlabel\n</text>\n\
<line opacity=\"1\" stroke=\"#EEEEEE\" stroke-width=\"1\" x1=\"92\" y1=\"245\" x2=\"92\" y2=\"36\"/>\n\
<line opacity=\"1\" stroke=\"#EEEEEE\" stroke-width=\"1\" x1=\"80\" y1=\"40\" x2=\"600\" y2=\"40\"/>\n\
<line opacity=\"1\" stroke=\"#EEEEEE\" stroke-width=\"1\" x1=\"1\" y1=\"2\" x2=\"3\" y2=\"4\"/>\n\
<line opacity=\"1\" stroke=\"#000000\" stroke-width=\"1\" x1=\"1\" y1=\"2\" x2=\"1\" y2=\"9\"/>\n\
</svg>\n";
        let out = compact(svg, &[]);
        let want = "<svg width=\"10\" height=\"10\">\n\
<rect x=\"0\" y=\"0\" width=\"10\" height=\"10\" fill=\"#FFFFFF\" stroke=\"none\"/>\n\
<path fill=\"none\" stroke=\"#1F77B4\" stroke-width=\"1\" stroke-dasharray=\"7 5\" d=\"M92 245l1-1 2 6-5 0\"/>\n\
<path fill=\"none\" opacity=\"0.5\" stroke=\"#000000\" stroke-width=\"2\" d=\"M1 2l-4-6\"/>\n\
<text x=\"5\" y=\"5\">\nlabel\n</text>\n\
<path fill=\"none\" stroke=\"#EEEEEE\" stroke-width=\"1\" d=\"M92 245V36M80 40H600M1 2L3 4\"/>\n\
<path fill=\"none\" stroke=\"#000000\" stroke-width=\"1\" d=\"M1 2V9\"/>\n\
</svg>\n";
        assert_eq!(out, want);
    }

    #[test]
    fn unknown_polylines_pass_unchanged() {
        let odd = "<polyline fill=\"none\" stroke=\"#000000\" points=\"1.5,2 3,4\"/>";
        assert_eq!(compact(odd, &[]), format!("{odd}\n"));
        let extra = "<polyline fill=\"none\" class=\"a\" points=\"1,2 3,4\"/>";
        assert_eq!(compact(extra, &[]), format!("{extra}\n"));
    }
}
