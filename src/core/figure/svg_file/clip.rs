//! Geometry clipped to a rectangle of the image, in pixels: segments (Liang–Barsky) and closed
//! rings (Sutherland–Hodgman).

use super::layout::Rect;

/// The part of segment `a → b` inside `rect` (Liang–Barsky), if any.
pub(super) fn clip_segment(a: [f64; 2], b: [f64; 2], rect: Rect) -> Option<([f64; 2], [f64; 2])> {
    let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
    let (mut t0, mut t1) = (0.0f64, 1.0f64);
    for (p, q) in [
        (-dx, a[0] - rect.left),
        (dx, rect.right() - a[0]),
        (-dy, a[1] - rect.top),
        (dy, rect.bottom() - a[1]),
    ] {
        if p == 0.0 {
            if q < 0.0 {
                return None;
            }
        } else {
            let t = q / p;
            if p < 0.0 {
                t0 = t0.max(t);
            } else {
                t1 = t1.min(t);
            }
        }
    }
    if t0 > t1 {
        return None;
    }
    let at = |t: f64| {
        if t == 0.0 {
            a
        } else if t == 1.0 {
            b
        } else {
            [a[0] + t * dx, a[1] + t * dy]
        }
    };
    Some((at(t0), at(t1)))
}

/// The part of the closed ring inside `rect` (Sutherland–Hodgman); a ring entirely inside comes
/// back unchanged, vertex for vertex.
pub(super) fn clip_ring(ring: Vec<[f64; 2]>, rect: Rect) -> Vec<[f64; 2]> {
    let mut out = ring;
    for (axis, bound, keep_above) in [
        (0, rect.left, true),
        (0, rect.right(), false),
        (1, rect.top, true),
        (1, rect.bottom(), false),
    ] {
        let input = std::mem::take(&mut out);
        let Some(&last) = input.last() else {
            break;
        };
        let inside = |p: [f64; 2]| {
            if keep_above {
                p[axis] >= bound
            } else {
                p[axis] <= bound
            }
        };
        let cross = |a: [f64; 2], b: [f64; 2]| {
            let t = (bound - a[axis]) / (b[axis] - a[axis]);
            let mut p = [a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])];
            p[axis] = bound;
            p
        };
        let mut prev = last;
        for cur in input {
            match (inside(prev), inside(cur)) {
                (true, true) => out.push(cur),
                (true, false) => out.push(cross(prev, cur)),
                (false, true) => {
                    out.push(cross(prev, cur));
                    out.push(cur);
                }
                (false, false) => {}
            }
            prev = cur;
        }
    }
    out
}
