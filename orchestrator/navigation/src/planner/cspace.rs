//! The map geometry the planners share: the exact Euclidean distance transform of the
//! occupied cells, the cells a disc or a convex polygon overlaps, and convex hulls.
use crate::grid::{OccupancyGrid, Rect, convex_polygon_overlaps_rect};

/// Squared Euclidean distance transform along one line (Felzenszwalb–Huttenlocher): `f` the
/// input (0 at sites, a large value elsewhere), the result written to `d`.
fn edt_1d(f: &[f64], d: &mut [f64], v: &mut [usize], z: &mut [f64]) {
    let n = f.len();
    let mut k = 0usize;
    v[0] = 0;
    z[0] = f64::NEG_INFINITY;
    z[1] = f64::INFINITY;
    for q in 1..n {
        // Drop the parabolas that the new one (from site q) hides; z[0] = −∞ stops the loop.
        loop {
            let p = v[k];
            let s = ((f[q] + (q * q) as f64) - (f[p] + (p * p) as f64)) / (2.0 * (q - p) as f64);
            if s > z[k] {
                k += 1;
                v[k] = q;
                z[k] = s;
                z[k + 1] = f64::INFINITY;
                break;
            }
            k -= 1;
        }
    }
    k = 0;
    for (q, out) in d.iter_mut().enumerate() {
        while z[k + 1] < q as f64 {
            k += 1;
        }
        let p = v[k];
        let diff = q as f64 - p as f64;
        *out = diff * diff + f[p];
    }
}

/// The exact Euclidean distance, m, from each cell's centre to the nearest occupied cell's
/// centre (`f64::INFINITY` if nothing is occupied), row-major.
pub fn distance_transform(grid: &OccupancyGrid) -> Vec<f64> {
    let g = grid.geometry();
    let (nx, ny) = (g.nx, g.ny);
    const FAR: f64 = 1e20;
    let n = nx.max(ny);
    let (mut f, mut d, mut v, mut z) = (
        vec![0.0; n],
        vec![0.0; n],
        vec![0usize; n],
        vec![0.0; n + 1],
    );
    let mut sq: Vec<f64> = grid
        .cells()
        .iter()
        .map(|&o| if o { 0.0 } else { FAR })
        .collect();
    for i in 0..nx {
        for j in 0..ny {
            f[j] = sq[j * nx + i];
        }
        edt_1d(&f[..ny], &mut d[..ny], &mut v[..ny], &mut z[..ny + 1]);
        for j in 0..ny {
            sq[j * nx + i] = d[j];
        }
    }
    for j in 0..ny {
        f[..nx].copy_from_slice(&sq[j * nx..(j + 1) * nx]);
        edt_1d(&f[..nx], &mut d[..nx], &mut v[..nx], &mut z[..nx + 1]);
        sq[j * nx..(j + 1) * nx].copy_from_slice(&d[..nx]);
    }
    sq.into_iter()
        .map(|s| {
            if s >= FAR * 0.5 {
                f64::INFINITY
            } else {
                s.sqrt() * g.resolution
            }
        })
        .collect()
}

/// The cell offsets `(di, dj)` a disc of `radius` centred at a cell's centre overlaps with
/// positive area: the distance from the centre to the square of cell `(di, dj)`,
/// `res · hypot(max(0, |di| − ½), max(0, |dj| − ½))`, is below the radius.
pub fn disc_footprint(radius: f64, resolution: f64) -> Vec<(i64, i64)> {
    let reach = (radius / resolution).ceil() as i64 + 1;
    let mut cells = Vec::new();
    for dj in -reach..=reach {
        for di in -reach..=reach {
            let gx = ((di.abs() as f64) - 0.5).max(0.0) * resolution;
            let gy = ((dj.abs() as f64) - 0.5).max(0.0) * resolution;
            if gx * gx + gy * gy < radius * radius {
                cells.push((di, dj));
            }
        }
    }
    cells
}

/// The cell offsets a convex polygon given relative to a cell's centre overlaps with positive
/// area (each cell tested exactly against the polygon).
pub fn polygon_footprint(poly: &[[f64; 2]], resolution: f64) -> Vec<(i64, i64)> {
    let h = 0.5 * resolution;
    let reach = poly
        .iter()
        .map(|p| p[0].abs().max(p[1].abs()))
        .fold(0.0, f64::max);
    let reach = (reach / resolution).ceil() as i64 + 1;
    let mut cells = Vec::new();
    for dj in -reach..=reach {
        for di in -reach..=reach {
            let (cx, cy) = (di as f64 * resolution, dj as f64 * resolution);
            let rect = Rect {
                x_min: cx - h,
                y_min: cy - h,
                x_max: cx + h,
                y_max: cy + h,
            };
            if convex_polygon_overlaps_rect(poly, &rect) {
                cells.push((di, dj));
            }
        }
    }
    cells
}

/// The convex hull of points (monotone chain), counter-clockwise.
pub fn convex_hull(points: &[[f64; 2]]) -> Vec<[f64; 2]> {
    let mut pts = points.to_vec();
    pts.sort_by(|a, b| a[0].total_cmp(&b[0]).then(a[1].total_cmp(&b[1])));
    pts.dedup();
    if pts.len() < 3 {
        return pts;
    }
    let cross = |o: [f64; 2], a: [f64; 2], b: [f64; 2]| {
        (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])
    };
    let mut hull: Vec<[f64; 2]> = Vec::with_capacity(2 * pts.len());
    for pass in 0..2 {
        let start = hull.len();
        let iter: Box<dyn Iterator<Item = &[f64; 2]>> = if pass == 0 {
            Box::new(pts.iter())
        } else {
            Box::new(pts.iter().rev())
        };
        for &p in iter {
            while hull.len() >= start + 2
                && cross(hull[hull.len() - 2], hull[hull.len() - 1], p) <= 0.0
            {
                hull.pop();
            }
            hull.push(p);
        }
        hull.pop();
    }
    hull
}
