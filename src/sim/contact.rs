//! Force–penetration contact laws and the geometry of superellipsoid-versus-plate and
//! superellipsoid-versus-superellipsoid contacts, computed by SeatLab (not rapier's solver).

use glam::{DMat3, DVec3};

use super::superellipsoid::Superellipsoid;
use crate::scene::{ContactLaw, FrictionDesc, PlateDesc};

/// Per-pair contact memory (largest penetration reached, for hysteresis).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ContactState {
    /// Largest penetration since the pair last separated.
    pub max_depth_m: f64,
    /// Whether the pair touched at the previous step (a plate contact starts only at its face).
    pub touching: bool,
}

/// Deepest first-step penetration of a plate contact beyond the closing distance of two steps:
/// a body found deeper than this without having touched came in through the plate's edge (it
/// is beside or behind the face, as a hand swinging round a backrest) and gets no force.
pub const ENTRY_SLACK_M: f64 = 1e-3;

/// Normal force for penetration `depth_m` ≥ 0 at rate `rate_m_per_s` (positive: closing).
///
/// `geom` gives the contact area and displaced volume for the polytropic law. The state is
/// updated (call once per step and pair).
pub fn normal_force_n(
    law: &ContactLaw,
    depth_m: f64,
    rate_m_per_s: f64,
    geom: &CapGeometry,
    state: &mut ContactState,
) -> f64 {
    let f = match law {
        ContactLaw::Linear { stiffness_n_per_m, damping_n_s_per_m } => {
            stiffness_n_per_m * depth_m + damping_n_s_per_m * rate_m_per_s
        }
        ContactLaw::Table { loading_mm_n, unloading_stiffness_n_per_m, damping_n_s_per_m } => {
            let load = |d: f64| table_force(loading_mm_n, d * 1e3);
            let elastic = if depth_m >= state.max_depth_m {
                state.max_depth_m = depth_m;
                load(depth_m)
            } else {
                let peak = load(state.max_depth_m);
                (peak - unloading_stiffness_n_per_m * (state.max_depth_m - depth_m)).min(load(depth_m))
            };
            elastic.max(0.0) + damping_n_s_per_m * rate_m_per_s
        }
        ContactLaw::Polytropic { p0_pa, v0_m3, gamma, vn0_m_per_s } => {
            let (area, dvol) = geom.area_and_volume(depth_m);
            let dvol = dvol.min(0.95 * v0_m3);
            p0_pa * area * (v0_m3 / (v0_m3 - dvol)).powf(*gamma) * (1.0 + (rate_m_per_s / vn0_m_per_s).tanh())
        }
    };
    f.max(0.0)
}

/// Piecewise-linear table force (mm → N), extrapolated with the last slope.
pub(crate) fn table_force(pts: &[(f64, f64)], d_mm: f64) -> f64 {
    if d_mm <= 0.0 || pts.len() < 2 {
        return 0.0;
    }
    let k = pts.partition_point(|p| p.0 <= d_mm).clamp(1, pts.len() - 1);
    let (x0, y0) = pts[k - 1];
    let (x1, y1) = pts[k];
    y0 + (y1 - y0) * (d_mm - x0) / (x1 - x0)
}

/// Regularised Coulomb friction force for tangential velocity `v_t`.
pub fn friction_force_n(f: &FrictionDesc, normal_n: f64, v_t: DVec3) -> DVec3 {
    let speed = v_t.length();
    if speed < 1e-12 {
        return DVec3::ZERO;
    }
    -f.mu * normal_n * (speed / f.v0_m_per_s).tanh() * (v_t / speed)
}

/// Local cap dimensions of a body at a contact: in-plane extents a, b and normal extent c.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct CapGeometry {
    /// In-plane half extent along the first tangent.
    pub a_m: f64,
    /// In-plane half extent along the second tangent.
    pub b_m: f64,
    /// Extent along the normal.
    pub c_m: f64,
}

impl CapGeometry {
    /// Area A = πab(2δ/c − δ²/c²) and volume ΔV = πab(δ²/c − δ³/(3c²)) of an ellipsoid cap of depth δ.
    pub fn area_and_volume(&self, depth_m: f64) -> (f64, f64) {
        let d = depth_m.clamp(0.0, self.c_m);
        let c = self.c_m.max(1e-9);
        let pab = std::f64::consts::PI * self.a_m * self.b_m;
        (pab * (2.0 * d / c - d * d / (c * c)), pab * (d * d / c - d * d * d / (3.0 * c * c)))
    }
}

/// What a plate is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PlateKind {
    /// The seat cushion.
    Cushion,
    /// The backrest.
    Backrest,
    /// A headrest (one per occupant on a bench).
    Headrest,
    /// One of the interior's plates.
    Interior(crate::scene::InteriorPlate),
    /// A plate of the scene's `plates` list.
    Scene,
    /// The face of a guided impactor (moves with it).
    Impactor,
    /// The steering wheel's hub or rim.
    SteeringWheel,
}

/// A vehicle-fixed rectangular contact plate.
#[derive(Clone, Debug, PartialEq)]
pub struct Plate {
    /// Name in channels.
    pub name: String,
    /// What the plate is (identifies seat parts without their names).
    pub kind: PlateKind,
    /// Face centre.
    pub center_m: DVec3,
    /// Outward unit normal.
    pub normal: DVec3,
    /// In-plane unit axis of `half_length_m`.
    pub u: DVec3,
    /// In-plane unit axis of `half_width_m` (closest to y; to z for a face towards ±y).
    pub w: DVec3,
    /// Half length.
    pub half_length_m: f64,
    /// Half width.
    pub half_width_m: f64,
    /// Contacts deeper than this are ignored.
    pub thickness_m: f64,
    /// Normal law.
    pub law: ContactLaw,
    /// Friction.
    pub friction: FrictionDesc,
    /// Names of the bodies it contacts (empty: all).
    pub bodies: Vec<String>,
    /// Velocity of the plate relative to the vehicle (non-zero only on a suspended seat).
    pub velocity_m_per_s: DVec3,
    /// Whether the plate belongs to the seat (moves with a seat suspension).
    pub on_seat: bool,
    /// A round face: the contact point lies between these radii from the centre (inner, outer),
    /// in place of the rectangle test (a steering wheel's hub and rim).
    pub ring_m: Option<(f64, f64)>,
}

impl Plate {
    /// Builds a plate from its description (a non-zero normal: validated).
    pub fn from_desc(default_name: &str, d: &PlateDesc) -> Self {
        let v = |t: (f64, f64, f64)| DVec3::new(t.0, t.1, t.2);
        let normal = v(d.normal).normalize_or_zero();
        Self::new(
            d.name.clone().unwrap_or_else(|| default_name.to_owned()),
            v(d.center_mm) * 1e-3,
            normal,
            d.half_length_mm * 1e-3,
            d.half_width_mm * 1e-3,
            d.thickness_mm * 1e-3,
            d.law.clone(),
            d.friction.clone(),
            d.bodies.clone(),
        )
    }

    /// Builds a plate with in-plane axes derived from the normal.
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        name: String,
        center_m: DVec3,
        normal: DVec3,
        half_length_m: f64,
        half_width_m: f64,
        thickness_m: f64,
        law: ContactLaw,
        friction: FrictionDesc,
        bodies: Vec<String>,
    ) -> Self {
        // The width runs along y projected into the face; for a face towards ±y (a door) along z.
        let across = if normal.y.abs() > 0.999 { DVec3::Z } else { DVec3::Y };
        let w = (across - across.dot(normal) * normal).normalize_or_zero();
        let u = w.cross(normal);
        Self {
            name,
            kind: PlateKind::Scene,
            center_m,
            normal,
            u,
            w,
            half_length_m,
            half_width_m,
            thickness_m,
            law,
            friction,
            bodies,
            velocity_m_per_s: DVec3::ZERO,
            on_seat: false,
            ring_m: None,
        }
    }

    /// Sets what the plate is.
    pub fn with_kind(mut self, kind: PlateKind) -> Self {
        self.kind = kind;
        self
    }

    /// Whether the plate contacts the named body.
    pub fn applies_to(&self, body: &str) -> bool {
        self.bodies.is_empty() || self.bodies.iter().any(|b| b == body)
    }

    /// Penetration of a posed superellipsoid: (depth, deepest point) when in contact with the face.
    pub fn penetration(&self, shape: &Superellipsoid, world_from_body: &DMat3, center: DVec3) -> Option<(f64, DVec3)> {
        let n_local = world_from_body.transpose() * self.normal;
        let p = center + *world_from_body * shape.support_point(-n_local);
        let depth = -self.normal.dot(p - self.center_m);
        if depth <= 0.0 || depth > self.thickness_m {
            return None;
        }
        let rel = p - self.center_m;
        let inside = match self.ring_m {
            Some((inner, outer)) => {
                let r = (rel - rel.dot(self.normal) * self.normal).length();
                r >= inner && r <= outer
            }
            None => rel.dot(self.u).abs() <= self.half_length_m && rel.dot(self.w).abs() <= self.half_width_m,
        };
        inside.then_some((depth, p))
    }

    /// Whether a solid held by the sphere of `radius_m` about `center` is certainly clear of the
    /// plate's slab (above its face or below its back): then [`Plate::penetration`] is `None`.
    /// `radius_m` must bound the solid ([`Superellipsoid::bounding_radius_m`]).
    #[inline]
    pub fn out_of_reach(&self, center: DVec3, radius_m: f64) -> bool {
        let height = self.normal.dot(center - self.center_m);
        height > radius_m || height < -(radius_m + self.thickness_m)
    }

    /// Signed penetration (negative: gap) ignoring the face extent, for positioning.
    pub fn signed_depth(&self, shape: &Superellipsoid, world_from_body: &DMat3, center: DVec3) -> f64 {
        let n_local = world_from_body.transpose() * self.normal;
        let p = center + *world_from_body * shape.support_point(-n_local);
        -self.normal.dot(p - self.center_m)
    }
}

/// Cap geometry of a posed superellipsoid against a plane of unit normal `normal` (world).
pub fn cap_geometry(shape: &Superellipsoid, world_from_body: &DMat3, normal: DVec3) -> CapGeometry {
    let r_t = world_from_body.transpose();
    let n = r_t * normal;
    let t1 = n.any_orthonormal_vector();
    let t2 = n.cross(t1);
    CapGeometry { a_m: shape.support(t1), b_m: shape.support(t2), c_m: shape.support(n) }
}

/// Penetration of two posed superellipsoids by support functions over candidate axes
/// (centre line and both bodies' principal axes): returns (depth, unit normal from A to B, point).
/// A negative depth means separated along the returned axis (the search stops at the first such axis).
///
/// The minimum overlap over a finite axis set bounds the true penetration depth from above; for
/// the limb/torso pairs it is used on, the centre line or a principal axis is near the optimum.
pub fn pair_penetration(
    a: (&Superellipsoid, &DMat3, DVec3),
    b: (&Superellipsoid, &DMat3, DVec3),
) -> (f64, DVec3, DVec3) {
    let axes = trial_axes(a, b);
    let mut best = (f64::INFINITY, DVec3::X, DVec3::ZERO);
    for (_, u) in trial_directions(&axes) {
        let found = along(a, b, u);
        if found.0 < 0.0 {
            // A separating axis: no contact (early exit, the common case).
            return found;
        }
        if found.0 < best.0 {
            best = found;
        }
    }
    best
}

/// The seven trial axes of [`pair_penetration`]: the centre line (zero where the centres meet),
/// then A's and B's principal axes.
fn trial_axes(a: (&Superellipsoid, &DMat3, DVec3), b: (&Superellipsoid, &DMat3, DVec3)) -> [DVec3; 7] {
    let (ra, rb) = (a.1, b.1);
    let mut axes = [DVec3::ZERO; 7];
    axes[0] = (b.2 - a.2).normalize_or_zero();
    for k in 0..3 {
        axes[1 + k] = ra.col(k);
        axes[4 + k] = rb.col(k);
    }
    axes
}

/// The 14 trial directions in the search's order, each with its number: axis i along +, then −.
fn trial_directions(axes: &[DVec3; 7]) -> impl Iterator<Item = (usize, DVec3)> + '_ {
    axes.iter()
        .enumerate()
        .filter(|(_, axis)| **axis != DVec3::ZERO)
        .flat_map(|(i, &axis)| [(2 * i, axis), (2 * i + 1, -axis)])
}

/// Overlap of the two solids along the unit direction `u` (A's support along u, B's along −u,
/// less the centres' separation along u), with `u` and the midpoint of the two support points.
#[inline(always)]
fn along(
    (sa, ra, ca): (&Superellipsoid, &DMat3, DVec3),
    (sb, rb, cb): (&Superellipsoid, &DMat3, DVec3),
    u: DVec3,
) -> (f64, DVec3, DVec3) {
    let pa = ca + *ra * sa.support_point(ra.transpose() * u);
    let pb = cb + *rb * sb.support_point(rb.transpose() * -u);
    (u.dot(pa - pb), u, 0.5 * (pa + pb))
}

/// Support, along the world direction `u` (or −u: the same), of the ellipsoid with the solid's
/// semi-axes and axes `r`: √(Σ a_k² (r_k·u)²). A superellipsoid of degree n ≥ 2 holds that
/// ellipsoid, so this bounds its support from below; for an ellipsoid it is its support.
#[inline(always)]
fn ellipsoid_support(s: &Superellipsoid, r: &DMat3, u: DVec3) -> f64 {
    (DVec3::new(r.x_axis.dot(u), r.y_axis.dot(u), r.z_axis.dot(u)) * s.semi_axes_m).length()
}

/// Which of [`pair_penetration`]'s 14 trial directions (7 axes, each both ways) separated a pair
/// at its last search; none after a search that found no separating direction. Speed only: a
/// pair that stays apart is usually separated by the same direction the next step.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct SeparatingAxisHint(Option<u8>);

/// How far two solids overlap beyond `allowance_m` (≥ 0), with [`pair_penetration`]'s normal and
/// point; `None` where they do not. The answer is [`pair_penetration`]'s to the bit, found with
/// less work:
///
/// - pairs whose bounding boxes already settle it skip the search
///   ([`pair_within_allowance_by_boxes`]);
/// - the direction in `hint`, which separated the pair at its last search, is tried first (any
///   separating direction means `None`);
/// - a direction is evaluated only where a lower bound of its overlap (both solids replaced by
///   their inscribed ellipsoids, [`ellipsoid_support`]) does not already exceed the smallest
///   overlap found: such a direction can neither separate nor be the minimum. The minimum and its
///   first-in-order tie are those of the full search.
pub fn pair_depth_beyond(
    a: (&Superellipsoid, &DMat3, DVec3),
    b: (&Superellipsoid, &DMat3, DVec3),
    allowance_m: f64,
    hint: &mut SeparatingAxisHint,
) -> Option<(f64, DVec3, DVec3)> {
    if pair_within_allowance_by_boxes(a, b, allowance_m) {
        return None;
    }
    let axes = trial_axes(a, b);
    let mut best = (f64::INFINITY, DVec3::X, DVec3::ZERO);
    // The number of the direction `best` was found along (none yet: past the last).
    let mut best_k = 14;
    if let Some(k) = hint.0.map(usize::from) {
        let axis = axes[k / 2];
        if axis != DVec3::ZERO {
            let found = along(a, b, if k % 2 == 0 { axis } else { -axis });
            if found.0 < 0.0 {
                return None;
            }
            (best, best_k) = (found, k);
        }
    }
    // Lower bounds of each direction's overlap; −∞ (no bound) for a degree below 2.
    const MARGIN_M: f64 = 1e-9;
    let bounded = a.0.exponent >= 2.0 && b.0.exponent >= 2.0;
    let d = b.2 - a.2;
    let mut lower = [f64::NEG_INFINITY; 14];
    if bounded {
        for (i, &u) in axes.iter().enumerate() {
            let reach = ellipsoid_support(a.0, a.1, u) + ellipsoid_support(b.0, b.1, u);
            let gap = u.dot(d);
            (lower[2 * i], lower[2 * i + 1]) = (reach - gap - MARGIN_M, reach + gap - MARGIN_M);
        }
    }
    // The direction with the smallest bound first, then the rest in order.
    let tried = best_k;
    let first = trial_directions(&axes).min_by(|x, y| lower[x.0].total_cmp(&lower[y.0]))?;
    for (k, u) in std::iter::once(first).chain(trial_directions(&axes).filter(|x| x.0 != first.0)) {
        if k == tried || lower[k] > best.0 {
            continue;
        }
        let found = along(a, b, u);
        if found.0 < 0.0 {
            *hint = SeparatingAxisHint(Some(k as u8));
            return None;
        }
        if found.0 < best.0 || (found.0 == best.0 && k < best_k) {
            (best, best_k) = (found, k);
        }
    }
    *hint = SeparatingAxisHint(None);
    let (overlap, n, at) = best;
    let depth = overlap - allowance_m;
    (depth > 0.0).then_some((depth, n, at))
}

/// Whether [`pair_penetration`]'s depth is at most `allowance_m` (≥ 0) for certain, decided on
/// the same axes with each solid replaced by its bounding box (a superellipsoid lies inside its
/// box, so the box's overlap along an axis bounds the solid's from above). `false` means only
/// "not decided here": the exact search must run. Culling with it changes no result: where it
/// says `true`, the exact depth is at most `allowance_m` too (1 nm of margin covers rounding).
fn pair_within_allowance_by_boxes(
    a: (&Superellipsoid, &DMat3, DVec3),
    b: (&Superellipsoid, &DMat3, DVec3),
    allowance_m: f64,
) -> bool {
    let (sa, ra, ca) = a;
    let (sb, rb, cb) = b;
    let (ea, eb) = (sa.semi_axes_m, sb.semi_axes_m);
    let d = cb - ca;
    let limit = allowance_m - 1e-9;
    // The centre line, unnormalised: reach(d) − |d|² < limit |d|.
    let (da, db) = (ra.transpose() * d, rb.transpose() * d);
    let len = d.length();
    if len > 0.0 && da.abs().dot(ea) + db.abs().dot(eb) - len * len < limit * len {
        return true;
    }
    // A's axis k reaches a_k + Σ_j |c_jk| b_j, B's axis j reaches Σ_k |c_jk| a_k + b_j, with
    // c_jk = b_j · a_k (B's axes in A's); the centres are da_k, db_j apart along them.
    let c = (rb.transpose() * *ra).abs();
    let cols = [c.x_axis, c.y_axis, c.z_axis];
    let rows = [c.row(0), c.row(1), c.row(2)];
    (0..3).any(|k| ea[k] + cols[k].dot(eb) - da[k].abs() < limit)
        || (0..3).any(|j| rows[j].dot(ea) + eb[j] - db[j].abs() < limit)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn table_law_unloads_elastically_from_peak() {
        let law = ContactLaw::Table {
            loading_mm_n: vec![(0.0, 0.0), (10.0, 1000.0), (20.0, 3000.0)],
            unloading_stiffness_n_per_m: 1e6,
            damping_n_s_per_m: 0.0,
        };
        let g = CapGeometry::default();
        let mut st = ContactState::default();
        assert!((normal_force_n(&law, 0.015, 0.0, &g, &mut st) - 2000.0).abs() < 1e-9);
        // 1 mm back: 2000 − 1e6·0.001 = 1000 N (below the loading curve's 1800 N).
        assert!((normal_force_n(&law, 0.014, 0.0, &g, &mut st) - 1000.0).abs() < 1e-9);
        // Unloaded to zero before reaching zero depth: permanent set.
        assert_eq!(normal_force_n(&law, 0.012, 0.0, &g, &mut st), 0.0);
    }

    #[test]
    fn polytropic_law_matches_formula() {
        let law = ContactLaw::Polytropic { p0_pa: 2580.0, v0_m3: 0.016, gamma: 1.4, vn0_m_per_s: 0.1 };
        let g = CapGeometry { a_m: 0.1, b_m: 0.1, c_m: 0.1 };
        let mut st = ContactState::default();
        let d = 0.02;
        let (area, dv) = g.area_and_volume(d);
        let expected = 2580.0 * area * (0.016 / (0.016 - dv)).powf(1.4);
        assert!((normal_force_n(&law, d, 0.0, &g, &mut st) - expected).abs() < 1e-9);
        assert!(area > 0.0 && dv > 0.0);
    }

    /// The box cull never claims "within the allowance" where the exact search finds more.
    #[test]
    fn box_cull_agrees_with_the_exact_search() {
        let mut rnd = crate::sim::test_uniform(0x2545_f491_4f6c_dd1d);
        let (mut culled, mut contacts) = (0, 0);
        for _ in 0..20_000 {
            let mut shape = || Superellipsoid {
                semi_axes_m: DVec3::new(0.02 + 0.1 * rnd(), 0.02 + 0.1 * rnd(), 0.02 + 0.1 * rnd()),
                exponent: 2.0 + 4.0 * rnd(),
            };
            let (sa, sb) = (shape(), shape());
            let mut rot = || {
                DMat3::from_quat(glam::DQuat::from_xyzw(rnd() - 0.5, rnd() - 0.5, rnd() - 0.5, rnd() - 0.5).normalize())
            };
            let (ra, rb) = (rot(), rot());
            let cb = DVec3::new(rnd() - 0.5, rnd() - 0.5, rnd() - 0.5) * 0.4;
            let allowance = if rnd() < 0.5 { 0.0 } else { 0.01 * rnd() };
            let (depth, _, _) = pair_penetration((&sa, &ra, DVec3::ZERO), (&sb, &rb, cb));
            if pair_within_allowance_by_boxes((&sa, &ra, DVec3::ZERO), (&sb, &rb, cb), allowance) {
                assert!(depth <= allowance, "culled, but the exact depth is {depth} > {allowance}");
                culled += 1;
            } else if depth > allowance {
                contacts += 1;
            }
        }
        assert!(culled > 5_000 && contacts > 1_000, "culled {culled}, contacts {contacts}");
    }

    /// [`pair_depth_beyond`], with a hint carried along a moving pair's steps and without one,
    /// gives the bits of the definition: [`pair_penetration`]'s full search, less the allowance.
    #[test]
    fn hinted_pruned_search_gives_the_full_searchs_answer() {
        let mut rnd = crate::sim::test_uniform(0x9e37_79b9_7f4a_7c15);
        let bits =
            |r: Option<(f64, DVec3, DVec3)>| r.map(|(d, n, p)| [d, n.x, n.y, n.z, p.x, p.y, p.z].map(f64::to_bits));
        let (mut hinted_steps, mut contacts, mut separated) = (0, 0, 0);
        for _ in 0..400 {
            let mut shape = || Superellipsoid {
                semi_axes_m: DVec3::new(0.02 + 0.1 * rnd(), 0.02 + 0.1 * rnd(), 0.02 + 0.1 * rnd()),
                exponent: if rnd() < 0.3 { 2.0 } else { 2.0 + 4.0 * rnd() },
            };
            let (sa, sb) = (shape(), shape());
            let mut vec = || DVec3::new(rnd() - 0.5, rnd() - 0.5, rnd() - 0.5);
            let (c0, v, w_a, w_b) = (vec() * 0.4, vec() * 0.02, vec() * 0.2, vec() * 0.2);
            let allowance = if rnd() < 0.5 { 0.0 } else { 0.005 * rnd() };
            let mut hint = SeparatingAxisHint::default();
            for step in 0..60 {
                let t = step as f64;
                let ra = DMat3::from_quat(glam::DQuat::from_scaled_axis(w_a * t));
                let rb = DMat3::from_quat(glam::DQuat::from_scaled_axis(w_b * t));
                let cb = c0 + v * t;
                let (a, b) = ((&sa, &ra, DVec3::ZERO), (&sb, &rb, cb));
                hinted_steps += usize::from(hint.0.is_some());
                let with = pair_depth_beyond(a, b, allowance, &mut hint);
                let without = pair_depth_beyond(a, b, allowance, &mut SeparatingAxisHint::default());
                // The definition: the full search in order, then the allowance.
                let (overlap, n, at) = pair_penetration(a, b);
                let plain = (overlap - allowance > 0.0).then_some((overlap - allowance, n, at));
                assert_eq!(bits(with), bits(plain), "step {step}, hinted");
                assert_eq!(bits(without), bits(plain), "step {step}");
                if with.is_some() {
                    contacts += 1;
                } else {
                    separated += 1;
                }
            }
        }
        assert!(hinted_steps > 5_000 && contacts > 500 && separated > 5_000, "{hinted_steps} {contacts} {separated}");
    }

    /// The culls of plate and pair contacts by bounding spheres never drop a contact: over
    /// random poses of the neck link (degree 4.17) and the upper arm (3.22), every pose the exact
    /// test finds touching is within reach of [`Superellipsoid::bounding_radius_m`]. The largest
    /// semi-axis, the radius these culls used before, misses some of them.
    #[test]
    fn bounding_sphere_culls_keep_every_contact_of_superellipsoids() {
        let neck = Superellipsoid { semi_axes_m: DVec3::new(0.0436368, 0.0480845, 0.035), exponent: 4.17 };
        let arm = Superellipsoid { semi_axes_m: DVec3::new(0.0407666, 0.040614, 0.139424), exponent: 3.22 };
        let plate = Plate::new(
            "headrest".into(),
            DVec3::ZERO,
            DVec3::X,
            1.0,
            1.0,
            0.05,
            ContactLaw::Linear { stiffness_n_per_m: 1e4, damping_n_s_per_m: 0.0 },
            FrictionDesc { mu: 0.0, v0_m_per_s: 0.01 },
            vec![],
        );
        let mut rnd = crate::sim::test_uniform(0x5eed_0bad_cafe_f00d);
        let (mut plate_hits, mut plate_missed_before, mut pair_hits, mut pair_missed_before) = (0, 0, 0, 0);
        for _ in 0..20_000 {
            let q = glam::DQuat::from_euler(glam::EulerRot::XYZ, 6.3 * rnd(), 6.3 * rnd(), 6.3 * rnd());
            let r = DMat3::from_quat(q);
            let centre = DVec3::new(0.04 + 0.02 * rnd(), 0.1 * rnd() - 0.05, 0.0);
            if plate.penetration(&neck, &r, centre).is_some() {
                plate_hits += 1;
                assert!(!plate.out_of_reach(centre, neck.bounding_radius_m()), "a touching pose culled at {centre}");
                plate_missed_before += usize::from(plate.out_of_reach(centre, neck.semi_axes_m.max_element()));
            }
            let qb = glam::DQuat::from_euler(glam::EulerRot::XYZ, 6.3 * rnd(), 6.3 * rnd(), 6.3 * rnd());
            let rb = DMat3::from_quat(qb);
            let d = DVec3::new(0.15 + 0.05 * rnd(), 0.03 * rnd(), 0.03 * rnd());
            let (depth, _, _) = pair_penetration((&neck, &r, DVec3::ZERO), (&arm, &rb, d));
            if depth > 0.0 {
                pair_hits += 1;
                assert!(
                    d.length() <= neck.bounding_radius_m() + arm.bounding_radius_m(),
                    "a touching pair culled at {d}"
                );
                let before = neck.semi_axes_m.max_element() + arm.semi_axes_m.max_element();
                pair_missed_before += usize::from(d.length() > before);
            }
        }
        assert!(plate_hits > 1_000 && pair_hits > 500, "{plate_hits} {pair_hits}");
        assert!(plate_missed_before > 50 && pair_missed_before > 20, "{plate_missed_before} {pair_missed_before}");
    }

    #[test]
    fn pair_of_spheres_overlap_along_centre_line() {
        let s = Superellipsoid { semi_axes_m: DVec3::splat(0.1), exponent: 2.0 };
        let r = DMat3::IDENTITY;
        let (depth, n, _) = pair_penetration((&s, &r, DVec3::ZERO), (&s, &r, DVec3::new(0.15, 0.05, 0.0)));
        let expected = 0.2 - (0.15f64 * 0.15 + 0.05 * 0.05).sqrt();
        assert!((depth - expected).abs() < 1e-12, "{depth} vs {expected}");
        assert!(n.x > 0.9);
    }
}
