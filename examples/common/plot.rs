//! Log-log line plots drawn into an `RgbImage`: a grey grid at each decade (and lighter lines
//! between), tick labels, one coloured line with its own marker per series, a legend and a title.

use image::{Rgb, RgbImage};

use crate::font;

/// One line of a plot: points `(x, y)`, both positive.
pub struct Series {
    pub label: String,
    pub points: Vec<(f64, f64)>,
}

pub struct Plot {
    pub title: String,
    pub x_label: String,
    pub y_label: String,
    pub series: Vec<Series>,
    /// Draw a dashed grey line of slope 1 (time proportional to size) through the first point of
    /// the first series, labelled "linear" in the legend.
    pub linear_guide: bool,
}

const SIZE: (u32, u32) = (900, 560);
/// The plot area inside the image: left, top, right, bottom.
const AREA: (f64, f64, f64, f64) = (96.0, 56.0, 870.0, 480.0);
const WHITE: Rgb<u8> = Rgb([255, 255, 255]);
const INK: Rgb<u8> = Rgb([40, 40, 40]);
const GRID: Rgb<u8> = Rgb([205, 205, 205]);
const MINOR: Rgb<u8> = Rgb([235, 235, 235]);
const GUIDE: Rgb<u8> = Rgb([150, 150, 150]);
const COLOURS: [Rgb<u8>; 5] = [
    Rgb([31, 119, 180]),
    Rgb([230, 115, 0]),
    Rgb([44, 160, 44]),
    Rgb([214, 39, 40]),
    Rgb([148, 103, 189]),
];

#[derive(Clone, Copy)]
enum Marker {
    Circle,
    Square,
    Triangle,
    Diamond,
}
const MARKERS: [Marker; 4] = [
    Marker::Circle,
    Marker::Square,
    Marker::Triangle,
    Marker::Diamond,
];

/// A logarithmic axis from `lo` to `hi` (powers of ten at or around the data).
#[derive(Clone, Copy)]
struct Axis {
    lo: f64,
    hi: f64,
}

impl Axis {
    /// The range covering `values`, widened by 5% of its span (in log) at each end so that no
    /// marker sits on the frame.
    fn around(values: impl Iterator<Item = f64>) -> Self {
        let (mut min, mut max) = (f64::INFINITY, 0.0f64);
        for v in values.filter(|v| *v > 0.0 && v.is_finite()) {
            min = min.min(v);
            max = max.max(v);
        }
        if !min.is_finite() {
            return Self { lo: 1.0, hi: 10.0 };
        }
        // At least a factor of 4 in all, so that two ticks are labelled.
        let span = (max / min).log10().max(0.6);
        let mid = (max * min).sqrt().log10();
        Self {
            lo: 10f64.powf(mid - 0.55 * span),
            hi: 10f64.powf(mid + 0.55 * span),
        }
    }

    /// This range raised at the top so that the values fill only the lower `fill` of it,
    /// leaving room for the legend.
    fn with_headroom(self, fill: f64) -> Self {
        let (lo, hi) = (self.lo.log10(), self.hi.log10());
        Self {
            lo: self.lo,
            hi: 10f64.powf(lo + (hi - lo) / fill),
        }
    }

    /// Where `v` falls, from 0 at `lo` to 1 at `hi`.
    fn frac(self, v: f64) -> f64 {
        (v.log10() - self.lo.log10()) / (self.hi.log10() - self.lo.log10())
    }

    /// The values to label: each power of ten in range, and 2 and 5 times them when the axis
    /// spans fewer than three decades.
    fn labelled(self) -> Vec<f64> {
        let decades = (self.hi / self.lo).log10();
        let (a, b) = (self.lo.log10().floor(), self.hi.log10().ceil());
        nice_steps(a, b)
            .into_iter()
            .filter(|&t| self.contains(t))
            .filter(|&t| decades < 3.0 || is_power_of_ten(t))
            .collect()
    }

    /// Every `m * 10^e` (m = 1..9) in range, for the grid.
    fn grid(self) -> Vec<(f64, bool)> {
        let (a, b) = (
            self.lo.log10().floor() as i32,
            self.hi.log10().ceil() as i32,
        );
        (a..=b)
            .flat_map(|e| (1..10).map(move |m| (f64::from(m) * 10f64.powi(e), m == 1)))
            .filter(|&(t, _)| self.contains(t))
            .collect()
    }

    fn contains(self, t: f64) -> bool {
        t >= self.lo * 0.9999 && t <= self.hi * 1.0001
    }
}

fn is_power_of_ten(t: f64) -> bool {
    (t.log10() - t.log10().round()).abs() < 1e-9
}

/// 1, 2 and 5 times each power of ten from `10^a` to `10^b`, ascending.
fn nice_steps(a: f64, b: f64) -> Vec<f64> {
    let (a, b) = (a as i32, b as i32);
    (a..=b)
        .flat_map(|e| [1.0, 2.0, 5.0].map(|m| m * 10f64.powi(e)))
        .collect()
}

/// A tick label: `100k`, `2M`, `0.5`, `1.5k`.
pub fn si(v: f64) -> String {
    let (scaled, suffix) = if v >= 1e9 {
        (v / 1e9, "G")
    } else if v >= 1e6 {
        (v / 1e6, "M")
    } else if v >= 1e3 {
        (v / 1e3, "k")
    } else {
        (v, "")
    };
    // Enough decimals for values below 1 (0.5, 0.02, 0.001).
    let decimals = if scaled < 1.0 {
        (-scaled.log10().floor()).max(0.0) as usize
    } else {
        3
    };
    let mut s = format!("{scaled:.decimals$}");
    while s.contains('.') && (s.ends_with('0') || s.ends_with('.')) {
        s.pop();
    }
    s + suffix
}

/// Draws `plot`.
pub fn draw(plot: &Plot) -> RgbImage {
    let mut img = RgbImage::from_pixel(SIZE.0, SIZE.1, WHITE);
    let xs = plot
        .series
        .iter()
        .flat_map(|s| s.points.iter().map(|p| p.0));
    let ys = plot
        .series
        .iter()
        .flat_map(|s| s.points.iter().map(|p| p.1));
    let (xa, ya) = (Axis::around(xs), Axis::around(ys).with_headroom(0.75));
    let (left, top, right, bottom) = AREA;
    let px = |x: f64| left + xa.frac(x) * (right - left);
    let py = |y: f64| bottom - ya.frac(y) * (bottom - top);

    for (t, major) in xa.grid() {
        let x = px(t).round();
        line(
            &mut img,
            (x, top),
            (x, bottom),
            if major { GRID } else { MINOR },
            1.0,
            None,
        );
    }
    for (t, major) in ya.grid() {
        let y = py(t).round();
        line(
            &mut img,
            (left, y),
            (right, y),
            if major { GRID } else { MINOR },
            1.0,
            None,
        );
    }
    for t in xa.labelled() {
        let s = si(t);
        let x = px(t);
        line(&mut img, (x, bottom), (x, bottom + 6.0), INK, 1.0, None);
        text(
            &mut img,
            &s,
            x - text_width(&s, 2) / 2.0,
            bottom + 12.0,
            2,
            INK,
        );
    }
    for t in ya.labelled() {
        let s = si(t);
        let y = py(t);
        line(&mut img, (left - 6.0, y), (left, y), INK, 1.0, None);
        text(
            &mut img,
            &s,
            left - 12.0 - text_width(&s, 2),
            y - 7.0,
            2,
            INK,
        );
    }
    // The frame.
    for (a, b) in [
        ((left, top), (right, top)),
        ((right, top), (right, bottom)),
        ((right, bottom), (left, bottom)),
        ((left, bottom), (left, top)),
    ] {
        line(&mut img, a, b, INK, 1.0, None);
    }

    let mut legend: Vec<(String, Rgb<u8>, Option<Marker>)> = Vec::new();
    let mut plot_points: Vec<(f64, f64)> = Vec::new();
    if plot.linear_guide
        && let Some(&(x0, y0)) = plot.series.first().and_then(|s| s.points.first())
    {
        // y = y0 * x / x0, clipped to the plot's range.
        let (mut a, mut b) = (xa.lo, xa.hi);
        a = a.max(ya.lo * x0 / y0);
        b = b.min(ya.hi * x0 / y0);
        if a < b {
            let (ya_, yb_) = (y0 * a / x0, y0 * b / x0);
            let (p, q) = ((px(a), py(ya_)), (px(b), py(yb_)));
            line(&mut img, p, q, GUIDE, 1.5, Some((8.0, 6.0)));
            plot_points.extend((0..=64).map(|i| {
                let t = f64::from(i) / 64.0;
                (p.0 + t * (q.0 - p.0), p.1 + t * (q.1 - p.1))
            }));
            legend.push(("linear".into(), GUIDE, None));
        }
    }
    for (i, s) in plot.series.iter().enumerate() {
        let colour = COLOURS[i % COLOURS.len()];
        let marker = MARKERS[i % MARKERS.len()];
        let mut pts: Vec<(f64, f64)> = s
            .points
            .iter()
            .filter(|p| p.0 > 0.0 && p.1 > 0.0)
            .map(|&(x, y)| (px(x), py(y)))
            .collect();
        pts.sort_by(|a, b| a.0.total_cmp(&b.0));
        for w in pts.windows(2) {
            line(&mut img, w[0], w[1], colour, 2.5, None);
            plot_points.extend((0..=32).map(|i| {
                let t = f64::from(i) / 32.0;
                (
                    w[0].0 + t * (w[1].0 - w[0].0),
                    w[0].1 + t * (w[1].1 - w[0].1),
                )
            }));
        }
        plot_points.extend(&pts);
        for &p in &pts {
            mark(&mut img, p, marker, colour);
        }
        legend.push((s.label.clone(), colour, Some(marker)));
    }

    // The legend, in the corner of the plot area the lines cross least.
    let row = 24.0;
    let width = legend
        .iter()
        .map(|(l, _, _)| text_width(l, 2))
        .fold(0.0, f64::max)
        + 62.0;
    let height = row * legend.len() as f64 + 10.0;
    let (lx, ly) = legend_corner(&plot_points, width, height);
    fill_rect(&mut img, lx, ly, width, height, WHITE);
    for (a, b) in [
        ((lx, ly), (lx + width, ly)),
        ((lx + width, ly), (lx + width, ly + height)),
        ((lx + width, ly + height), (lx, ly + height)),
        ((lx, ly + height), (lx, ly)),
    ] {
        line(&mut img, a, b, GRID, 1.0, None);
    }
    for (i, (label, colour, marker)) in legend.iter().enumerate() {
        let y = ly + 5.0 + row * i as f64 + row / 2.0;
        let dash = if marker.is_none() {
            Some((8.0, 6.0))
        } else {
            None
        };
        line(&mut img, (lx + 8.0, y), (lx + 44.0, y), *colour, 2.5, dash);
        if let Some(m) = marker {
            mark(&mut img, (lx + 26.0, y), *m, *colour);
        }
        text(&mut img, label, lx + 52.0, y - 7.0, 2, INK);
    }

    let w = text_width(&plot.title, 3);
    text(
        &mut img,
        &plot.title,
        (f64::from(SIZE.0) - w) / 2.0,
        12.0,
        3,
        INK,
    );
    let w = text_width(&plot.x_label, 2);
    text(
        &mut img,
        &plot.x_label,
        left + (right - left - w) / 2.0,
        bottom + 42.0,
        2,
        INK,
    );
    let w = text_width(&plot.y_label, 2);
    text_up(
        &mut img,
        &plot.y_label,
        14.0,
        top + (bottom - top + w) / 2.0,
        2,
        INK,
    );
    img
}

/// The top left corner of a `w x h` legend: the top corner of the plot area (the left one first)
/// whose box holds the fewest of `points`.
fn legend_corner(points: &[(f64, f64)], w: f64, h: f64) -> (f64, f64) {
    let (left, top, right, _) = AREA;
    let m = 12.0;
    let corners = [(left + m, top + m), (right - m - w, top + m)];
    let count = |&(x, y): &(f64, f64)| {
        points
            .iter()
            .filter(|p| {
                p.0 >= x - 8.0 && p.0 <= x + w + 8.0 && p.1 >= y - 8.0 && p.1 <= y + h + 8.0
            })
            .count()
    };
    corners
        .iter()
        .copied()
        .min_by_key(count)
        .unwrap_or(corners[0])
}

/// Width of `s` drawn at `scale`, pixels.
fn text_width(s: &str, scale: u32) -> f64 {
    let n = s.chars().count() as f64;
    (n * f64::from(font::WIDTH + 1) - 1.0) * f64::from(scale)
}

/// Draws `s` with its top left corner at `(x, y)`.
fn text(img: &mut RgbImage, s: &str, x: f64, y: f64, scale: u32, colour: Rgb<u8>) {
    glyphs(img, s, scale, colour, |gx, gy| {
        (x as i64 + gx, y as i64 + gy)
    });
}

/// Draws `s` reading upwards, starting at `(x, y)` (the bottom left of the first glyph's cell,
/// seen rotated).
fn text_up(img: &mut RgbImage, s: &str, x: f64, y: f64, scale: u32, colour: Rgb<u8>) {
    glyphs(img, s, scale, colour, |gx, gy| {
        (x as i64 + gy, y as i64 - gx)
    });
}

/// Draws each lit font pixel of `s` through `place`, which maps a pixel offset along and across
/// the text to the image.
fn glyphs(
    img: &mut RgbImage,
    s: &str,
    scale: u32,
    colour: Rgb<u8>,
    place: impl Fn(i64, i64) -> (i64, i64),
) {
    let sc = i64::from(scale);
    for (i, c) in s.chars().enumerate() {
        let rows = font::glyph(c);
        let x0 = i as i64 * i64::from(font::WIDTH + 1) * sc;
        for (r, bits) in rows.iter().enumerate() {
            for col in 0..font::WIDTH {
                if bits >> (font::WIDTH - 1 - col) & 1 == 0 {
                    continue;
                }
                for dy in 0..sc {
                    for dx in 0..sc {
                        let (px, py) = place(x0 + i64::from(col) * sc + dx, r as i64 * sc + dy);
                        put(img, px, py, colour, 1.0);
                    }
                }
            }
        }
    }
}

fn put(img: &mut RgbImage, x: i64, y: i64, colour: Rgb<u8>, alpha: f64) {
    if x < 0 || y < 0 || x >= i64::from(img.width()) || y >= i64::from(img.height()) {
        return;
    }
    let p = img.get_pixel_mut(x as u32, y as u32);
    for c in 0..3 {
        let v = f64::from(p.0[c]) * (1.0 - alpha) + f64::from(colour.0[c]) * alpha;
        p.0[c] = v.round() as u8;
    }
}

fn fill_rect(img: &mut RgbImage, x: f64, y: f64, w: f64, h: f64, colour: Rgb<u8>) {
    for py in y as i64..(y + h) as i64 {
        for px in x as i64..(x + w) as i64 {
            put(img, px, py, colour, 1.0);
        }
    }
}

/// An anti-aliased segment of `width` pixels; `dash` = (on, off) lengths for a dashed line.
fn line(
    img: &mut RgbImage,
    a: (f64, f64),
    b: (f64, f64),
    colour: Rgb<u8>,
    width: f64,
    dash: Option<(f64, f64)>,
) {
    let (dx, dy) = (b.0 - a.0, b.1 - a.1);
    let len2 = dx * dx + dy * dy;
    let half = width / 2.0;
    let pad = half + 1.0;
    let (x0, x1) = (a.0.min(b.0) - pad, a.0.max(b.0) + pad);
    let (y0, y1) = (a.1.min(b.1) - pad, a.1.max(b.1) + pad);
    for y in y0.floor() as i64..=y1.ceil() as i64 {
        for x in x0.floor() as i64..=x1.ceil() as i64 {
            let (cx, cy) = (x as f64 + 0.5, y as f64 + 0.5);
            let t = if len2 > 0.0 {
                (((cx - a.0) * dx + (cy - a.1) * dy) / len2).clamp(0.0, 1.0)
            } else {
                0.0
            };
            if let Some((on, off)) = dash
                && (t * len2.sqrt()) % (on + off) > on
            {
                continue;
            }
            let (ex, ey) = (cx - (a.0 + t * dx), cy - (a.1 + t * dy));
            let d = (ex * ex + ey * ey).sqrt();
            let alpha = (half + 0.5 - d).clamp(0.0, 1.0);
            if alpha > 0.0 {
                put(img, x, y, colour, alpha);
            }
        }
    }
}

/// A filled marker centred at `c`, with a white rim so that overlapping lines stay readable.
fn mark(img: &mut RgbImage, c: (f64, f64), marker: Marker, colour: Rgb<u8>) {
    let r = 5.5;
    let inside = |x: f64, y: f64, r: f64| -> f64 {
        // Signed distance to the marker's edge, negative inside.
        let (dx, dy) = (x - c.0, y - c.1);
        match marker {
            Marker::Circle => (dx * dx + dy * dy).sqrt() - r,
            Marker::Square => dx.abs().max(dy.abs()) - r * 0.85,
            Marker::Diamond => (dx.abs() + dy.abs()) / std::f64::consts::SQRT_2 - r * 0.8,
            Marker::Triangle => {
                // Pointing up (image y grows downwards); circumradius 1.3 r, inradius half that.
                let big = 1.3 * r;
                (dy - big / 2.0).max(0.866 * dx.abs() - 0.5 * dy - big / 2.0)
            }
        }
    };
    for y in (c.1 - r - 3.0) as i64..=(c.1 + r + 3.0) as i64 {
        for x in (c.0 - r - 3.0) as i64..=(c.0 + r + 3.0) as i64 {
            let (cx, cy) = (x as f64 + 0.5, y as f64 + 0.5);
            let rim = (1.5 - inside(cx, cy, r + 1.5)).clamp(0.0, 1.0);
            if rim > 0.0 {
                put(img, x, y, WHITE, rim);
            }
            let fill = (0.5 - inside(cx, cy, r)).clamp(0.0, 1.0);
            if fill > 0.0 {
                put(img, x, y, colour, fill);
            }
        }
    }
}
