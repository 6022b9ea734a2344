//! The circumplex emotion space: words at angles, sectors between midpoints,
//! neutral in the middle.

use super::EmotionId;

mod radius;
pub use radius::neutral_threshold;

/// The emotion words sorted by angle, plus `neutral` as the last id.
#[derive(Debug, Clone)]
pub struct EmotionSpace {
    /// Names by id; the last is `neutral`.
    names: Vec<String>,
    /// Angle of each word in degrees, ascending.
    angles: Vec<f64>,
    /// Lower edge of each word's sector, in degrees on [0, 360).
    lower: Vec<f64>,
    /// The lower edges relative to the first one (ascending from 0), so a
    /// lookup needs no wrapping arithmetic.
    rel_lower: Vec<f64>,
    /// For each whole degree of the relative angle, the sector at that
    /// degree: a lookup starts there and steps over the (rare) edges inside
    /// the degree, instead of a binary search.
    sector_lut: Vec<u8>,
    /// For each whole degree, the number of words at or below it (the
    /// blend's lower word is found from there the same way).
    below_lut: Vec<u8>,
    /// The sectors' lower edges as pseudo-angles, ascending, with the word
    /// each one starts.
    pseudo_edges: Vec<(f64, EmotionId)>,
    /// For each pseudo-angle bucket, the number of edges below its start.
    pseudo_lut: Vec<u8>,
    /// For each pseudo-angle bucket with no edge in it nor within
    /// [`EDGE_MARGIN`] of it, its one sector; [`MIXED`] for the others.
    bucket_sector: Vec<u16>,
    /// The sectors of the points on the axes, by [`axis`]: `atan2` of such
    /// a point is one of five values, whatever its distance from the origin.
    axes: [EmotionId; 5],
    /// Below this radius the state is neutral.
    neutral_radius: f64,
    /// The smallest V² + A² whose square root is not below the neutral
    /// radius ([`neutral_threshold`]): a tick tests the squared radius
    /// against it, with no square root.
    neutral_below: f64,
    /// The URI of the vocabulary the words belong to (EmotionML's
    /// `category-set`).
    pub vocabulary: String,
}

/// Russell's 28 affect words, as the default profile names them.
pub const RUSSELL_28: [&str; 28] = [
    "happy",
    "delighted",
    "excited",
    "astonished",
    "aroused",
    "tense",
    "alarmed",
    "angry",
    "afraid",
    "annoyed",
    "distressed",
    "frustrated",
    "miserable",
    "sad",
    "gloomy",
    "depressed",
    "bored",
    "droopy",
    "tired",
    "sleepy",
    "calm",
    "relaxed",
    "satisfied",
    "at_ease",
    "content",
    "serene",
    "glad",
    "pleased",
];

/// The vocabulary of [`RUSSELL_28`] (`docs/russell-circumplex-28.emotionml`).
pub const RUSSELL_VOCABULARY: &str = "urn:appraise:vocabulary:russell-circumplex-28";

/// The vocabulary named for words that declare none (`check` warns).
pub const UNDECLARED_VOCABULARY: &str = "urn:appraise:vocabulary:undeclared";

/// Where a (valence, arousal) point falls.
///
/// The engine classifies every tick but few ticks are read at full detail,
/// so the angle and the blend are computed when asked for
/// ([`Classification::angle_deg`], [`EmotionSpace::blend`]): the sector is
/// found without trigonometry (see [`EmotionSpace::classify`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Classification {
    /// The emotion (neutral inside the neutral radius).
    pub emotion: EmotionId,
    /// The word whose sector holds the angle (even when neutral).
    pub sector: EmotionId,
    /// The point's valence.
    pub valence: f64,
    /// The point's arousal.
    pub arousal: f64,
}

impl Classification {
    /// sqrt(V^2 + A^2): the intensity (computed when read: a tick needs
    /// only to know whether it is below the neutral radius).
    pub fn radius(&self) -> f64 {
        (self.valence * self.valence + self.arousal * self.arousal).sqrt()
    }

    /// atan2(arousal, valence) in degrees on [0, 360).
    pub fn angle_deg(&self) -> f64 {
        angle_deg(self.valence, self.arousal)
    }
}

/// atan2(arousal, valence) in degrees on [0, 360).
fn angle_deg(valence: f64, arousal: f64) -> f64 {
    wrap(arousal.atan2(valence).to_degrees())
}

/// A pseudo-angle of a point: in [0, 4), growing with the true angle on
/// [0, 360) (one unit per quadrant), and costing one division instead of an
/// `atan2`. Only for points off both axes, and not near `f64::MAX`.
fn pseudo_angle(x: f64, y: f64) -> f64 {
    match (x > 0.0, y > 0.0) {
        (true, true) => y / (x + y),
        (false, true) => 1.0 + -x / (y - x),
        (false, false) => 2.0 + -y / (-x - y),
        (true, false) => 3.0 + x / (x - y),
    }
}

/// How close (in pseudo-angle) a point may come to a sector edge before the
/// sector is taken from the exact angle instead: far above the round-off of
/// either computation (~1e-15), far below any sector's width.
const EDGE_MARGIN: f64 = 1e-9;

/// Buckets of the pseudo-angle lookup: 256 per quadrant.
const PSEUDO_BUCKETS: usize = 1024;

/// A bucket of [`EmotionSpace::bucket_sector`] that holds an edge.
const MIXED: u16 = u16::MAX;

/// Coordinates beyond which the pseudo-angle's sums could overflow.
const HUGE: f64 = 1e300;

/// Which of `atan2`'s values on the axes a finite point with a zero
/// coordinate has: 0 (east, or the origin from +0), π (west, from +0
/// arousal), -π (west, from -0), π/2 (north), -π/2 (south).
fn axis(x: f64, y: f64) -> usize {
    if y == 0.0 {
        if x > 0.0 || (x == 0.0 && x.is_sign_positive()) {
            0
        } else if y.is_sign_positive() {
            1
        } else {
            2
        }
    } else if y > 0.0 {
        3
    } else {
        4
    }
}

/// A point on each of the axes, in [`axis`] order.
const AXIS_POINTS: [(f64, f64); 5] = [(1.0, 0.0), (-1.0, 0.0), (-1.0, -0.0), (0.0, 1.0), (0.0, -1.0)];

impl EmotionSpace {
    /// Build from (name, angle) pairs, which must be non-empty with distinct
    /// angles in [0, 360) (the checker guarantees it).
    pub fn new(mut words: Vec<(String, f64)>, neutral_radius: f64) -> Self {
        words.sort_by(|a, b| a.1.total_cmp(&b.1));
        let angles: Vec<f64> = words.iter().map(|w| w.1).collect();
        let n = angles.len();
        let lower = (0..n)
            .map(|i| {
                let this = angles.get(i).copied().unwrap_or(0.0);
                let prev = if i == 0 {
                    angles.get(n.wrapping_sub(1)).map_or(0.0, |a| a - 360.0)
                } else {
                    angles.get(i - 1).copied().unwrap_or(0.0)
                };
                ((prev + this) / 2.0).rem_euclid(360.0)
            })
            .collect::<Vec<f64>>();
        let base = lower.first().copied().unwrap_or(0.0);
        let rel_lower: Vec<f64> = lower.iter().map(|e| wrap(e - base)).collect();
        let sector_lut = (0..360)
            .map(|d| rel_lower.partition_point(|&e| e <= f64::from(d)).saturating_sub(1) as u8)
            .collect();
        let below_lut = (0..360)
            .map(|d| angles.partition_point(|&a| a <= f64::from(d)) as u8)
            .collect();
        let mut pseudo_edges: Vec<(f64, EmotionId)> = lower
            .iter()
            .enumerate()
            .map(|(i, e)| {
                let r = e.to_radians();
                (edge_pseudo_angle(*e, r.cos(), r.sin()), EmotionId(i as u16))
            })
            .collect();
        pseudo_edges.sort_by(|a, b| a.0.total_cmp(&b.0));
        let pseudo_lut = (0..PSEUDO_BUCKETS)
            .map(|b| {
                let start = b as f64 * 4.0 / PSEUDO_BUCKETS as f64;
                pseudo_edges.partition_point(|&(e, _)| e < start) as u8
            })
            .collect();
        let bucket_sector = bucket_sectors(&pseudo_edges);
        let mut names: Vec<String> = words.into_iter().map(|w| w.0).collect();
        names.push("neutral".to_string());
        let mut space = EmotionSpace {
            names,
            angles,
            lower,
            rel_lower,
            sector_lut,
            below_lut,
            pseudo_edges,
            pseudo_lut,
            bucket_sector,
            axes: [EmotionId(0); 5],
            neutral_radius,
            neutral_below: neutral_threshold(neutral_radius),
            vocabulary: RUSSELL_VOCABULARY.to_string(),
        };
        space.axes = AXIS_POINTS.map(|(x, y)| space.sector(angle_deg(x, y)));
        space
    }

    /// Below this radius the state is neutral.
    pub fn neutral_radius(&self) -> f64 {
        self.neutral_radius
    }

    /// Number of words (without neutral).
    pub fn words(&self) -> usize {
        self.angles.len()
    }

    /// Number of ids, neutral included.
    pub fn len(&self) -> usize {
        self.names.len()
    }

    /// Whether the space has no words.
    pub fn is_empty(&self) -> bool {
        self.angles.is_empty()
    }

    /// The neutral state's id.
    pub fn neutral(&self) -> EmotionId {
        EmotionId(self.angles.len() as u16)
    }

    /// An id's name (`"neutral"` for neutral).
    pub fn name(&self, id: EmotionId) -> &str {
        self.names.get(id.index()).map_or("neutral", String::as_str)
    }

    /// The id of a name, neutral included.
    pub fn id(&self, name: &str) -> Option<EmotionId> {
        self.names.iter().position(|n| n == name).map(|i| EmotionId(i as u16))
    }

    /// All names, neutral last.
    pub fn names(&self) -> impl Iterator<Item = &str> {
        self.names.iter().map(String::as_str)
    }

    /// A word's angle (None for neutral).
    pub fn angle(&self, id: EmotionId) -> Option<f64> {
        self.angles.get(id.index()).copied()
    }

    /// The sector's lower edge (None for neutral).
    pub fn lower_edge(&self, id: EmotionId) -> Option<f64> {
        self.lower.get(id.index()).copied()
    }

    /// Classify a point of the circumplex.
    ///
    /// The sector is the one [`EmotionSpace::sector`] gives for the point's
    /// angle, found from its pseudo-angle (one division, no `atan2`): the
    /// pseudo-angle orders points exactly as the angle does. Within
    /// [`EDGE_MARGIN`] of an edge, on an axis, or for non-finite input, the
    /// sector comes from the angle itself, so a point on the boundary falls
    /// where the angle says.
    #[inline(always)]
    pub fn classify(&self, valence: f64, arousal: f64) -> Classification {
        let sector = self
            .quick_sector(valence, arousal)
            .unwrap_or_else(|| self.sector(angle_deg(valence, arousal)));
        // `radius() < neutral_radius`, without the square root.
        let emotion = if valence * valence + arousal * arousal < self.neutral_below {
            self.neutral()
        } else {
            sector
        };
        Classification {
            emotion,
            sector,
            valence,
            arousal,
        }
    }

    /// The sector of a finite point that is not too far out: on an axis
    /// from the table of the axes; elsewhere from its pseudo-angle's bucket
    /// when no edge is near it, else by [`EmotionSpace::sector_by_pseudo_angle`]
    /// (None within [`EDGE_MARGIN`] of an edge).
    #[inline(always)]
    fn quick_sector(&self, x: f64, y: f64) -> Option<EmotionId> {
        if !(x.abs() < HUGE && y.abs() < HUGE) {
            return None;
        }
        if x == 0.0 || y == 0.0 {
            return self.axes.get(axis(x, y)).copied();
        }
        let q = pseudo_angle(x, y);
        // q * 256 is exact, so the bucket is exactly the one q falls in.
        match self.bucket_sector.get((q * (PSEUDO_BUCKETS as f64 / 4.0)) as usize) {
            Some(&sector) if sector != MIXED => Some(EmotionId(sector)),
            _ => self.sector_by_pseudo_angle(x, y),
        }
    }

    /// The sector of a point off the axes and away from every edge (and
    /// not so far out that the pseudo-angle's sums overflow).
    #[cold]
    #[inline(never)]
    fn sector_by_pseudo_angle(&self, x: f64, y: f64) -> Option<EmotionId> {
        if !(x.abs() < HUGE && y.abs() < HUGE && x != 0.0 && y != 0.0) {
            return None;
        }
        let q = pseudo_angle(x, y);
        let n = self.pseudo_edges.len();
        let bucket = ((q * (PSEUDO_BUCKETS as f64 / 4.0)) as usize).min(PSEUDO_BUCKETS - 1);
        let mut above = usize::from(*self.pseudo_lut.get(bucket)?);
        while self.pseudo_edges.get(above).is_some_and(|&(e, _)| e <= q) {
            above += 1;
        }
        // The edges on either side, the lower one wrapping below 0 and the
        // upper one above 4.
        let (lower, sector) = match above.checked_sub(1) {
            Some(i) => *self.pseudo_edges.get(i)?,
            None => self.pseudo_edges.last().map(|&(e, id)| (e - 4.0, id))?,
        };
        let upper = match self.pseudo_edges.get(above) {
            Some(&(e, _)) => e,
            None => self.pseudo_edges.first()?.0 + 4.0,
        };
        let clear = n > 0 && q - lower > EDGE_MARGIN && upper - q > EDGE_MARGIN;
        clear.then_some(sector)
    }

    /// The word whose half-open sector [lower, next lower) holds `angle`.
    #[cold]
    #[inline(never)]
    pub fn sector(&self, angle: f64) -> EmotionId {
        let Some(&base) = self.lower.first() else {
            return self.neutral();
        };
        let target = wrap(angle - base);
        let mut i = self.sector_lut.get(target as usize).map_or(0, |&i| usize::from(i));
        while self.rel_lower.get(i + 1).is_some_and(|&edge| edge <= target) {
            i += 1;
        }
        EmotionId(i as u16)
    }

    /// The two words whose angles bracket a point's angle, with linear
    /// weights summing to 1 (first is the one at or below the angle).
    pub fn blend(&self, c: &Classification) -> [(EmotionId, f64); 2] {
        self.blend_at(c.angle_deg())
    }

    /// [`EmotionSpace::blend`] of an angle in degrees on [0, 360).
    pub fn blend_at(&self, angle: f64) -> [(EmotionId, f64); 2] {
        let n = self.angles.len();
        let neutral = (self.neutral(), 0.0);
        if n == 0 {
            return [(self.neutral(), 1.0), neutral];
        }
        // The word at or below the angle, wrapping below the first.
        let mut below = self.below_lut.get(angle as usize).map_or(0, |&b| usize::from(b));
        while self.angles.get(below).is_some_and(|&a| a <= angle) {
            below += 1;
        }
        let lo = if below == 0 { n - 1 } else { below - 1 };
        let hi = (lo + 1) % n;
        let a_lo = self.angles.get(lo).copied().unwrap_or(0.0);
        let a_hi = self.angles.get(hi).copied().unwrap_or(0.0);
        let width = wrap(a_hi - a_lo);
        let from_lo = wrap(angle - a_lo);
        let w_lo = if width > 0.0 { 1.0 - from_lo / width } else { 1.0 };
        [(EmotionId(lo as u16), w_lo), (EmotionId(hi as u16), 1.0 - w_lo)]
    }
}

/// For each pseudo-angle bucket, its sector when no edge (nor an edge's
/// copy a turn below or above) lies in the bucket or within
/// [`EDGE_MARGIN`] of it: every pseudo-angle in such a bucket is then clear
/// of the edges and has the same edges below it, so
/// [`EmotionSpace::sector_by_pseudo_angle`] would give that sector for it.
fn bucket_sectors(edges: &[(f64, EmotionId)]) -> Vec<u16> {
    let width = 4.0 / PSEUDO_BUCKETS as f64;
    (0..PSEUDO_BUCKETS)
        .map(|b| {
            let (lo, hi) = (b as f64 * width, (b + 1) as f64 * width);
            let near = |e: f64| (lo - EDGE_MARGIN..=hi + EDGE_MARGIN).contains(&e);
            if edges.is_empty() || edges.iter().any(|&(e, _)| near(e) || near(e - 4.0) || near(e + 4.0)) {
                return MIXED;
            }
            let above = edges.partition_point(|&(e, _)| e <= lo);
            let lower = match above.checked_sub(1) {
                Some(i) => edges.get(i),
                None => edges.last(),
            };
            lower.map_or(MIXED, |&(_, id)| id.0)
        })
        .collect()
}

/// An edge's pseudo-angle from its angle in degrees and its unit vector;
/// edges on an axis take the quadrant boundary exactly.
fn edge_pseudo_angle(deg: f64, x: f64, y: f64) -> f64 {
    match deg {
        0.0 => 0.0,
        90.0 => 1.0,
        180.0 => 2.0,
        270.0 => 3.0,
        _ => pseudo_angle(x, y),
    }
}

/// A difference of two angles in [0, 360) (or an angle from atan2, in
/// (-180, 180]) mapped to [0, 360) without the cost of a float remainder.
fn wrap(d: f64) -> f64 {
    let d = if d < 0.0 { d + 360.0 } else { d };
    if d >= 360.0 { d - 360.0 } else { d }
}
