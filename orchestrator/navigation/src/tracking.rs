//! Moving obstacles in the range scans: the newest scan's hit points clustered, each cluster
//! told apart as static structure or a mover, and the movers tracked over the scans with a
//! constant-velocity Kalman filter on their centre.
//!
//! # Clusters
//! Hits of neighbouring rays (their ray indices at most [`MAX_RAY_GAP`] apart, across the seam
//! of a scan all round) belong to one cluster when their distance is at most
//! [`GAP_MIN`] + [`GAP_FACTOR`]·r·k·Δθ, r the nearer range, k the rays between them and Δθ the
//! ray spacing: the spacing of two hits on a surface at range r grows with r·Δθ, and with
//! 1/cos of the incidence, so the factor 3 joins a surface seen up to ≈ 70° off its normal.
//! A cluster's disc covers what a mover can be behind its visible side: its centre is the
//! points' centroid pushed back, away from the sensor, by half the cluster's extent (the
//! largest distance between two of its points), its radius the largest distance from that
//! centre to a point. That covers a disc of the extent's diameter whose front is the visible
//! arc, and a box as deep as its visible face is wide.
//!
//! # Movers and static structure
//! A cluster of at least [`MIN_POINTS`] points whose extent is at most [`MAX_EXTENT`] can be a
//! mover; larger ones (walls) and sparser ones never become tracks. A cluster with a point
//! within [`RANGE_EDGE`] of the maximum range may be cut short by it (a wall seen to the edge
//! of the range looks short): it keeps its track and the marks it made, but only scans that
//! see the whole cluster count towards confirming the track. A cluster is
//! evidence of motion when at least two of its points, and at least half of them, lie on cells
//! the map had seen free before the track touched them (log-odds at most the caller's
//! `free_below`, three free rays' worth on the sensed map: rays passed through them and
//! nothing was hit there). With range noise σ a point may lie up to 3σ off the surface it
//! saw, along its ray: it is on seen-free ground only when every cell its ray crosses within
//! that window is, and on an occupied cell when any is, so the short readings of a pillar
//! that land in front of it are no evidence. The map a track's own earlier hits marked does
//! not count: each track remembers the belief each cell had before its first hit on it. A track is a
//! **mover** once it is confirmed (associated in [`CONFIRM_HITS`] scans), its estimated speed
//! is at least [`MIN_SPEED`], its radius at most [`MAX_MOVER_RADIUS`], and either two of its scans were evidence of motion, or it moved
//! (its centre is more than [`MOVED_DISTANCE`] plus its diameter from where it was first
//! seen, its points do not lie on cells the map believed occupied before it, and the motion is
//! not along the long axis of an elongated cluster: a wall seen through a window slides along
//! itself as the robot drives). Every later cluster associated with a mover is a mover's
//! (a track that moved stays a mover). A static obstacle's hits land on cells rays end on and
//! never pass, so a static world has none.
//!
//! # Tracks
//! Association is global nearest neighbour: pairs of a predicted track and a cluster closer
//! than the gate [`GATE`] + 3σ (σ the predicted position's standard deviation with the
//! measurement's) are taken shortest first. The filter is a constant-velocity Kalman filter
//! per axis (white-noise acceleration [`ACCELERATION_STD`], measurement noise
//! [`MEASUREMENT_STD`], a first velocity of 0 ± [`INITIAL_SPEED_STD`]); both axes share one
//! covariance. A tentative track is dropped after [`TENTATIVE_MISSES`] scans without a
//! cluster, a confirmed one after [`DROP_MISSES`]. Its radius is the largest of its clusters'
//! radii.
use crate::signals::Sensing;

/// Smallest break distance between two neighbouring hits of one cluster, m.
pub const GAP_MIN: f64 = 0.1;
/// The break distance's growth with the rays' spacing at the hits' range (see the module docs).
pub const GAP_FACTOR: f64 = 3.0;
/// Neighbouring hits may be this many rays apart (one ray between them missing), rays.
pub const MAX_RAY_GAP: usize = 2;
/// Fewest points of a cluster that can become a track.
pub const MIN_POINTS: usize = 3;
/// Largest extent of a cluster that can become a track, m: larger ones are walls.
pub const MAX_EXTENT: f64 = 1.5;
/// A cluster with a point within this of the maximum range can be cut off by it (a wall
/// seen to the edge of the range looks short): its scans do not count towards confirming a
/// track, m.
pub const RANGE_EDGE: f64 = 0.25;
/// Smallest radius of a cluster's disc, m.
pub const MIN_RADIUS: f64 = 0.05;
/// The association gate's fixed part, m.
pub const GATE: f64 = 0.3;
/// Scans associated before a track is confirmed.
pub const CONFIRM_HITS: u32 = 3;
/// Scans a tentative track may go without a cluster before it is dropped.
pub const TENTATIVE_MISSES: u32 = 1;
/// Scans a confirmed track may go without a cluster (coasting at its velocity) before it is
/// dropped.
pub const DROP_MISSES: u32 = 5;
/// Scans of a track that must be evidence of motion.
pub const FREE_SCANS: u32 = 2;
/// Fewest points of a cluster on cells seen free for it to be evidence of motion.
pub const FREE_POINTS: usize = 3;
/// Least distance a mover's centre has gone from where it was first seen (and at least its
/// radius), m.
pub const MIN_TRAVEL: f64 = 0.2;
/// Smallest estimated speed of a mover, m/s.
pub const MIN_SPEED: f64 = 0.1;
/// How far beyond its diameter a track must have gone from where it was first seen to count
/// as moved without free-cell evidence, m.
pub const MOVED_DISTANCE: f64 = 0.3;
/// Largest radius of a track that can be a mover, m: a track whose disc grew larger is static
/// structure seen part by part (the end of a wall, the arm of a trap), whose centre drifts by
/// about its size as the robot sees other parts of it, and whose points can land on cells a
/// grazing ray freed. Movers are people and robots, well inside it.
pub const MAX_MOVER_RADIUS: f64 = 0.75;
/// Standard deviation of a cluster centre's measurement, m.
pub const MEASUREMENT_STD: f64 = 0.04;
/// Standard deviation of a mover's acceleration (white noise), m/s².
pub const ACCELERATION_STD: f64 = 0.3;
/// Standard deviation of a new track's velocity per axis, m/s.
pub const INITIAL_SPEED_STD: f64 = 1.0;
/// Most cells a track remembers the belief of before its first hit on them.
const MAX_MARKS: usize = 256;

/// One hit of a scan as the tracker sees it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ScanHit {
    /// Where the ray ended on an obstacle, m.
    pub point: [f64; 2],
    /// Index of its ray in the scan.
    pub ray: usize,
    /// Index of the map cell the point lies in (`None` off the map).
    pub cell: Option<usize>,
    /// With range noise, the cells its ray crosses where the surface it saw may lie: the
    /// range `window.0..window.1` of the scan's `window_cells` (empty for exact readings).
    pub window: (usize, usize),
}

/// One scan: its time, where it was cast from, its hits in ray order and its rays' layout.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrackerScan<'a> {
    /// When the scan was cast, s.
    pub time: f64,
    /// The rays' origin, m.
    pub origin: [f64; 2],
    /// The hits, in increasing ray order.
    pub hits: &'a [ScanHit],
    /// Number of rays of the scan.
    pub rays: usize,
    /// Angle between neighbouring rays, rad.
    pub spacing: f64,
    /// Whether the last ray and the first are neighbours (a scan all round).
    pub wraps: bool,
    /// The sensor's maximum range, m.
    pub max_range: f64,
    /// The cells of the hits' windows (see [`ScanHit::window`]).
    pub window_cells: &'a [usize],
}

impl<'a> TrackerScan<'a> {
    /// The layout of a [`Sensing`]'s scan at `time` with `hits` (ray spacing from its first
    /// two rays; all round when the spacing closes the circle to within a ray).
    pub fn of_sensing(time: f64, sensing: &Sensing<'_>, hits: &'a [ScanHit]) -> Self {
        let angles = sensing.ray_angles;
        let spacing = if angles.len() > 1 {
            (angles[1] - angles[0]).abs()
        } else {
            0.0
        };
        let span = spacing * angles.len() as f64;
        TrackerScan {
            time,
            origin: [sensing.scan_pose.x, sensing.scan_pose.y],
            hits,
            rays: angles.len(),
            spacing,
            wraps: angles.len() > 2 && (span - std::f64::consts::TAU).abs() < 0.5 * spacing,
            max_range: sensing.max_range,
            window_cells: &[],
        }
    }
}

/// How the map's belief about a cell reads as evidence (log-odds on the sensed map).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Evidence {
    /// A cell whose belief is at most this has been seen free.
    pub free_below: f64,
    /// A cell whose belief is above this is believed occupied.
    pub occupied_above: f64,
}

/// A cluster of a scan's hits (see the module docs).
#[derive(Debug, Clone, PartialEq)]
pub struct Cluster {
    /// Indices of its hits in the scan's `hits`.
    pub members: Vec<usize>,
    /// The points' mean, m.
    pub centroid: [f64; 2],
    /// Largest distance between two of its points, m.
    pub extent: f64,
    /// Centre of the disc that covers it: the centroid pushed back by half the extent, m.
    pub centre: [f64; 2],
    /// Radius of that disc, m (at least [`MIN_RADIUS`]).
    pub radius: f64,
    /// Largest range of its points, m.
    pub reach: f64,
}

impl Cluster {
    /// Whether it can be a mover's: at least [`MIN_POINTS`] points, an extent of at most
    /// [`MAX_EXTENT`].
    pub fn eligible(&self) -> bool {
        self.members.len() >= MIN_POINTS && self.extent <= MAX_EXTENT
    }

    /// Whether the range may cut it short: a point within [`RANGE_EDGE`] of the maximum
    /// range.
    pub fn cut(&self, max_range: f64) -> bool {
        self.reach > max_range - RANGE_EDGE
    }
}

fn dist(a: [f64; 2], b: [f64; 2]) -> f64 {
    (a[0] - b[0]).hypot(a[1] - b[1])
}

/// The clusters of a scan's hits (see the module docs), in ray order.
pub fn clusters(scan: &TrackerScan<'_>) -> Vec<Cluster> {
    let hits = scan.hits;
    let range = |h: &ScanHit| dist(h.point, scan.origin);
    let joined = |a: &ScanHit, b: &ScanHit, rays_apart: usize| {
        (1..=MAX_RAY_GAP).contains(&rays_apart)
            && dist(a.point, b.point)
                <= GAP_MIN + GAP_FACTOR * range(a).min(range(b)) * rays_apart as f64 * scan.spacing
    };
    let mut groups: Vec<Vec<usize>> = Vec::new();
    for (k, h) in hits.iter().enumerate() {
        match groups.last_mut() {
            Some(g) if joined(&hits[k - 1], h, h.ray - hits[k - 1].ray) => g.push(k),
            _ => groups.push(vec![k]),
        }
    }
    // Across the seam of a scan all round: the last group may continue into the first.
    if scan.wraps && groups.len() > 1 {
        let (first, last) = (
            hits[groups[0][0]],
            hits[*groups[groups.len() - 1].last().unwrap()],
        );
        if joined(&last, &first, first.ray + scan.rays - last.ray) {
            let tail = groups.pop().expect("more than one");
            groups[0].splice(0..0, tail);
        }
    }
    groups
        .into_iter()
        .map(|members| describe(scan, members))
        .collect()
}

/// A cluster's centroid, extent and covering disc.
fn describe(scan: &TrackerScan<'_>, members: Vec<usize>) -> Cluster {
    let points: Vec<[f64; 2]> = members.iter().map(|&k| scan.hits[k].point).collect();
    let n = points.len() as f64;
    let centroid = [
        points.iter().map(|p| p[0]).sum::<f64>() / n,
        points.iter().map(|p| p[1]).sum::<f64>() / n,
    ];
    let mut extent: f64 = 0.0;
    for (i, a) in points.iter().enumerate() {
        for b in &points[i + 1..] {
            extent = extent.max(dist(*a, *b));
        }
    }
    let centre = pushed_back(centroid, scan.origin, 0.5 * extent);
    let radius = covering_radius(&points, centre);
    let reach = points
        .iter()
        .map(|p| dist(*p, scan.origin))
        .fold(0.0, f64::max);
    Cluster {
        members,
        centroid,
        extent,
        centre,
        radius,
        reach,
    }
}

/// `point` moved `depth` farther from `origin`, m.
fn pushed_back(point: [f64; 2], origin: [f64; 2], depth: f64) -> [f64; 2] {
    let away = dist(point, origin);
    if away > 0.0 {
        let push = depth / away;
        [
            point[0] + push * (point[0] - origin[0]),
            point[1] + push * (point[1] - origin[1]),
        ]
    } else {
        point
    }
}

/// The radius of the disc about `centre` that holds `points`, at least [`MIN_RADIUS`], m.
fn covering_radius(points: &[[f64; 2]], centre: [f64; 2]) -> f64 {
    points
        .iter()
        .map(|p| dist(*p, centre))
        .fold(MIN_RADIUS, f64::max)
}

/// Whether a displacement runs along the long axis of an elongated point set (the long axis
/// at least three times the short one, the displacement within 30° of it).
fn along_long_axis(points: &[[f64; 2]], displacement: [f64; 2]) -> bool {
    let n = points.len() as f64;
    let m = [
        points.iter().map(|p| p[0]).sum::<f64>() / n,
        points.iter().map(|p| p[1]).sum::<f64>() / n,
    ];
    let (mut sxx, mut sxy, mut syy) = (0.0, 0.0, 0.0);
    for p in points {
        let (dx, dy) = (p[0] - m[0], p[1] - m[1]);
        sxx += dx * dx;
        sxy += dx * dy;
        syy += dy * dy;
    }
    let half_trace = 0.5 * (sxx + syy);
    let root = (0.25 * (sxx - syy) * (sxx - syy) + sxy * sxy).sqrt();
    let (major, minor) = (half_trace + root, (half_trace - root).max(0.0));
    if major < 9.0 * minor {
        return false;
    }
    let axis = 0.5 * (2.0 * sxy).atan2(sxx - syy);
    let (s, c) = axis.sin_cos();
    let len = displacement[0].hypot(displacement[1]);
    len > 0.0 && (displacement[0] * c + displacement[1] * s).abs() >= len * 30f64.to_radians().cos()
}

/// A tracked cluster: its filtered centre and velocity, its radius and its status.
#[derive(Debug, Clone, PartialEq)]
pub struct Track {
    /// A number of its own, in order of birth.
    pub id: u64,
    /// The filtered centre at `time`, m.
    pub position: [f64; 2],
    /// The filtered velocity, m/s.
    pub velocity: [f64; 2],
    /// The radius of the disc that covers it, m.
    pub radius: f64,
    /// How far behind its clusters' centroids its centre lies: half the largest extent seen, m.
    pub depth: f64,
    /// The time of the scan the filter has reached, s.
    pub time: f64,
    /// Scans associated with it whose cluster the range did not cut.
    pub hits: u32,
    /// Scans in a row without a cluster.
    pub misses: u32,
    /// Associated in [`CONFIRM_HITS`] scans.
    pub confirmed: bool,
    /// Classified as a moving obstacle (see the module docs).
    pub moving: bool,
    free_scans: u32,
    birth: [f64; 2],
    /// The shared per-axis covariance [[pp, pv], [pv, vv]].
    cov: [[f64; 2]; 2],
    /// (cell, belief before this track's first hit on it).
    marks: Vec<(usize, f64)>,
}

impl Track {
    fn new(id: u64, time: f64, cluster: &Cluster, cut: bool) -> Track {
        let r = MEASUREMENT_STD * MEASUREMENT_STD;
        Track {
            id,
            position: cluster.centre,
            velocity: [0.0; 2],
            radius: (cluster.radius + MEASUREMENT_STD).min(MAX_EXTENT),
            depth: 0.5 * cluster.extent,
            time,
            hits: u32::from(!cut),
            misses: 0,
            confirmed: false,
            moving: false,
            free_scans: 0,
            birth: cluster.centre,
            cov: [[r, 0.0], [0.0, INITIAL_SPEED_STD * INITIAL_SPEED_STD]],
            marks: Vec::new(),
        }
    }

    /// A confirmed moving obstacle.
    pub fn is_mover(&self) -> bool {
        self.confirmed && self.moving
    }

    /// The estimated speed, m/s.
    pub fn speed(&self) -> f64 {
        self.velocity[0].hypot(self.velocity[1])
    }

    /// The centre predicted at constant velocity at `time`, m.
    pub fn predicted(&self, time: f64) -> [f64; 2] {
        let dt = time - self.time;
        [
            self.position[0] + self.velocity[0] * dt,
            self.position[1] + self.velocity[1] * dt,
        ]
    }

    /// The filter's prediction step to `time`.
    fn predict(&mut self, time: f64) {
        let dt = time - self.time;
        if dt <= 0.0 {
            return;
        }
        self.position = self.predicted(time);
        let q = ACCELERATION_STD * ACCELERATION_STD;
        let [[a, b], [_, c]] = self.cov;
        let pp = a + 2.0 * dt * b + dt * dt * c + q * dt.powi(3) / 3.0;
        let pv = b + dt * c + q * dt * dt / 2.0;
        let vv = c + q * dt;
        self.cov = [[pp, pv], [pv, vv]];
        self.time = time;
    }

    /// The filter's measurement update with a centre `z`.
    fn correct(&mut self, z: [f64; 2]) {
        let [[a, b], [_, c]] = self.cov;
        let s = a + MEASUREMENT_STD * MEASUREMENT_STD;
        let (k0, k1) = (a / s, b / s);
        for ((p, v), z) in self.position.iter_mut().zip(&mut self.velocity).zip(z) {
            let innovation = z - *p;
            *p += k0 * innovation;
            *v += k1 * innovation;
        }
        let pv = (1.0 - k0) * b;
        self.cov = [[(1.0 - k0) * a, pv], [pv, c - k1 * b]];
    }

    /// The association gate around the predicted centre, m.
    fn gate(&self) -> f64 {
        GATE + 3.0 * (self.cov[0][0] + MEASUREMENT_STD * MEASUREMENT_STD).sqrt()
    }

    /// The belief of `cell` before this track's first hit on it.
    fn before(&self, cell: usize, belief: &impl Fn(usize) -> f64) -> f64 {
        self.marks
            .iter()
            .find(|(k, _)| *k == cell)
            .map_or_else(|| belief(cell), |&(_, l)| l)
    }
}

/// What the tracker made of a scan, for the map.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct ScanVerdict {
    /// Per hit of the scan: whether it belongs to a mover (and is kept out of the map).
    pub moving: Vec<bool>,
    /// Cells a track that just became a mover had marked, with the belief each had before:
    /// what the map should go back to.
    pub restore: Vec<(usize, f64)>,
}

/// The tracks of one run (see the module docs).
#[derive(Debug, Clone, PartialEq)]
pub struct Tracker {
    evidence: Evidence,
    tracks: Vec<Track>,
    next_id: u64,
    movers_seen: u64,
}

impl Tracker {
    /// A tracker without tracks that reads the map's belief by `evidence`.
    pub fn new(evidence: Evidence) -> Tracker {
        Tracker {
            evidence,
            tracks: Vec::new(),
            next_id: 0,
            movers_seen: 0,
        }
    }

    /// Every track, tentative ones included.
    pub fn tracks(&self) -> &[Track] {
        &self.tracks
    }

    /// The confirmed moving obstacles.
    pub fn movers(&self) -> impl Iterator<Item = &Track> + '_ {
        self.tracks.iter().filter(|t| t.is_mover())
    }

    /// Whether any track is a confirmed mover now.
    pub fn has_movers(&self) -> bool {
        self.tracks.iter().any(Track::is_mover)
    }

    /// How many tracks have become movers so far.
    pub fn movers_seen(&self) -> u64 {
        self.movers_seen
    }

    /// Take a scan: cluster it, associate the clusters with the tracks predicted to its time,
    /// update, classify, start and drop tracks. `belief` gives the map's belief about a cell
    /// before this scan is integrated.
    pub fn update(&mut self, scan: &TrackerScan<'_>, belief: impl Fn(usize) -> f64) -> ScanVerdict {
        let found = clusters(scan);
        let eligible: Vec<usize> = (0..found.len()).filter(|&c| found[c].eligible()).collect();
        for t in &mut self.tracks {
            t.predict(scan.time);
        }
        // Global nearest neighbour: the closest pairs within the gates first.
        let mut pairs: Vec<(f64, usize, usize)> = Vec::new();
        for (ti, t) in self.tracks.iter().enumerate() {
            for &c in &eligible {
                let d = dist(t.position, found[c].centre);
                if d <= t.gate() {
                    pairs.push((d, ti, c));
                }
            }
        }
        pairs.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)).then(a.2.cmp(&b.2)));
        let mut track_taken = vec![false; self.tracks.len()];
        let mut cluster_taken = vec![false; found.len()];
        let mut verdict = ScanVerdict {
            moving: vec![false; scan.hits.len()],
            restore: Vec::new(),
        };
        for (_, ti, c) in pairs {
            if track_taken[ti] || cluster_taken[c] {
                continue;
            }
            track_taken[ti] = true;
            cluster_taken[c] = true;
            self.associate(ti, scan, &found[c], &belief, &mut verdict);
        }
        for (ti, t) in self.tracks.iter_mut().enumerate() {
            if !track_taken[ti] {
                t.misses += 1;
            }
        }
        self.tracks.retain(|t| {
            t.misses
                <= if t.confirmed {
                    DROP_MISSES
                } else {
                    TENTATIVE_MISSES
                }
        });
        for &c in &eligible {
            if !cluster_taken[c] {
                let mut t = Track::new(
                    self.next_id,
                    scan.time,
                    &found[c],
                    found[c].cut(scan.max_range),
                );
                self.next_id += 1;
                remember(&mut t, scan, &found[c], &belief);
                self.tracks.push(t);
            }
        }
        verdict
    }

    /// Update track `ti` with `cluster`, classify it, and mark its hits in the verdict.
    fn associate(
        &mut self,
        ti: usize,
        scan: &TrackerScan<'_>,
        cluster: &Cluster,
        belief: &impl Fn(usize) -> f64,
        verdict: &mut ScanVerdict,
    ) {
        let ev = self.evidence;
        let t = &mut self.tracks[ti];
        // The centre measured at the track's depth, not the cluster's own: a ray more or less
        // at the edge of a mover changes its extent, not the mover's size.
        t.depth = t.depth.max(0.5 * cluster.extent);
        let centre = pushed_back(cluster.centroid, scan.origin, t.depth);
        let points: Vec<[f64; 2]> = cluster
            .members
            .iter()
            .map(|&k| scan.hits[k].point)
            .collect();
        t.correct(centre);
        t.radius = t
            .radius
            .max(covering_radius(&points, centre) + MEASUREMENT_STD)
            .min(MAX_EXTENT);
        t.hits += u32::from(!cluster.cut(scan.max_range));
        t.misses = 0;
        t.confirmed = t.hits >= CONFIRM_HITS;
        let (mut free, mut occupied) = (0, 0);
        for &k in &cluster.members {
            let hit = &scan.hits[k];
            let window = &scan.window_cells[hit.window.0..hit.window.1];
            // With range noise the point may lie up to the window off its surface: it is
            // on seen-free ground only when every cell of its window is, and on an occupied
            // cell when any is.
            let before = if window.is_empty() {
                hit.cell.map(|cell| t.before(cell, belief))
            } else {
                window
                    .iter()
                    .map(|&cell| t.before(cell, belief))
                    .reduce(f64::max)
            };
            if let Some(before) = before {
                free += usize::from(before <= ev.free_below);
                occupied += usize::from(before > ev.occupied_above);
            }
        }
        let n = cluster.members.len();
        if free >= FREE_POINTS && 2 * free >= n {
            t.free_scans += 1;
        }
        if !t.moving && t.confirmed && t.speed() >= MIN_SPEED && t.radius <= MAX_MOVER_RADIUS {
            let displacement = [t.position[0] - t.birth[0], t.position[1] - t.birth[1]];
            let travelled = displacement[0].hypot(displacement[1]);
            // A static object's centre drifts as the robot sees other sides of it, by less
            // than its size; a wall seen through a window slides along itself.
            let travels =
                travelled > MIN_TRAVEL.max(t.radius) && !along_long_axis(&points, displacement);
            let moved = travelled > MOVED_DISTANCE + 2.0 * t.radius && 2 * occupied < n;
            if travels && (t.free_scans >= FREE_SCANS || moved) {
                t.moving = true;
                self.movers_seen += 1;
                verdict.restore.append(&mut t.marks);
            }
        }
        if t.moving {
            for &k in &cluster.members {
                verdict.moving[k] = true;
            }
        } else {
            remember(t, scan, cluster, belief);
        }
    }
}

/// Remember the belief of the cells `cluster`'s hits land on that `t` has not hit before.
fn remember(
    t: &mut Track,
    scan: &TrackerScan<'_>,
    cluster: &Cluster,
    belief: &impl Fn(usize) -> f64,
) {
    for &k in &cluster.members {
        if let Some(cell) = scan.hits[k].cell
            && t.marks.len() < MAX_MARKS
            && !t.marks.iter().any(|(c, _)| *c == cell)
        {
            t.marks.push((cell, belief(cell)));
        }
    }
}
