//! Superellipsoid |x/a|^n + |y/b|^n + |z/c|^n = 1: support point, volume and inertia in closed form.

use glam::{DMat3, DVec3};

/// A superellipsoid in its own frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Superellipsoid {
    /// Semi-axes a, b, c.
    pub semi_axes_m: DVec3,
    /// Degree n ≥ 2 (2: ellipsoid; large: box).
    pub exponent: f64,
}

impl Superellipsoid {
    /// Half extents of a box about the centre that holds the posed solid (`world_from_body` its
    /// rotation): exact for an ellipsoid, √(Σ (R_ij a_j)²); for other degrees the box of the
    /// rotated bounding box [−a, a], Σ |R_ij| a_j (every degree's solid lies inside it).
    pub fn aabb_half_extents_m(&self, world_from_body: &DMat3) -> DVec3 {
        let a = self.semi_axes_m;
        let (c0, c1, c2) = (world_from_body.x_axis * a.x, world_from_body.y_axis * a.y, world_from_body.z_axis * a.z);
        if self.exponent == 2.0 { (c0 * c0 + c1 * c1 + c2 * c2).sqrt() } else { c0.abs() + c1.abs() + c2.abs() }
    }

    /// Radius of the smallest sphere about the centre that holds the solid: the largest |x| on
    /// the surface. With u_i = |x_i|/a_i on the unit n-sphere (Σ u_i^n = 1), Hölder's inequality
    /// with exponents n/2 and n/(n−2) gives |x|² = Σ a_i² u_i² ≤ (Σ a_i^(2n/(n−2)))^((n−2)/n),
    /// with equality where u_i^n ∝ a_i^(2n/(n−2)): the closed form is exact. For an ellipsoid
    /// (n = 2) it is the largest semi-axis; for n > 2 the corners reach beyond it (a neck link of
    /// degree 4.17 by 9 mm).
    pub fn bounding_radius_m(&self) -> f64 {
        let a = self.semi_axes_m;
        let n = self.exponent;
        if n <= 2.0 {
            return a.max_element();
        }
        // Scaled by the largest semi-axis so that the powers stay in range for any degree.
        let m = a.max_element();
        if m <= 0.0 {
            return 0.0;
        }
        let q = 2.0 * n / (n - 2.0);
        let s = a / m;
        let sum = s.x.powf(q) + s.y.powf(q) + s.z.powf(q);
        // Never below the largest semi-axis, which the surface reaches (guards rounding).
        (m * sum.powf(0.5 * (n - 2.0) / n)).max(m)
    }

    /// The surface point farthest along the unit direction `dir` (local frame).
    ///
    /// Lagrange condition of max d·x on the surface: x_i = sgn(d_i) a_i (a_i|d_i|)^(1/(n-1)) / N,
    /// N = (Σ (a_i|d_i|)^(n/(n-1)))^(1/n).
    pub fn support_point(&self, dir: DVec3) -> DVec3 {
        let a = self.semi_axes_m;
        let n = self.exponent;
        if (n - 2.0).abs() < 1e-12 {
            let w = a * a * dir;
            let norm = (w * dir).element_sum().sqrt();
            return if norm > 0.0 { w / norm } else { DVec3::ZERO };
        }
        let ad = (a * dir).abs();
        let e = 1.0 / (n - 1.0);
        let t = DVec3::new(ad.x.powf(e), ad.y.powf(e), ad.z.powf(e));
        let norm = (ad * t).element_sum().powf(1.0 / n);
        if norm <= 0.0 {
            return DVec3::ZERO;
        }
        DVec3::new(a.x * t.x * dir.x.signum(), a.y * t.y * dir.y.signum(), a.z * t.z * dir.z.signum()) / norm
    }

    /// Support function h(d) = max over the body of d·x (local frame, from the centre).
    pub fn support(&self, dir: DVec3) -> f64 {
        dir.dot(self.support_point(dir))
    }

    /// Implicit function value |x/a|^n + |y/b|^n + |z/c|^n (1 on the surface).
    pub fn implicit(&self, p: DVec3) -> f64 {
        let q = (p / self.semi_axes_m).abs();
        let n = self.exponent;
        q.x.powf(n) + q.y.powf(n) + q.z.powf(n)
    }

    /// The x of the front surface (x > 0) at local (y, z), or None outside the section.
    pub fn front_x(&self, y: f64, z: f64) -> Option<f64> {
        let a = self.semi_axes_m;
        let n = self.exponent;
        let r = 1.0 - (y / a.y).abs().powf(n) - (z / a.z).abs().powf(n);
        (r > 0.0).then(|| a.x * r.powf(1.0 / n))
    }

    /// Volume 8abc Γ(1+1/n)³ / Γ(1+3/n).
    pub fn volume_m3(&self) -> f64 {
        let a = self.semi_axes_m;
        let n = self.exponent;
        8.0 * a.x * a.y * a.z * gamma(1.0 + 1.0 / n).powi(3) / gamma(1.0 + 3.0 / n)
    }

    /// Principal inertia of a uniform solid of mass `mass_kg`: I_xx = m q(n) (b² + c²), etc.
    pub fn solid_inertia_kg_m2(&self, mass_kg: f64) -> DVec3 {
        let n = self.exponent;
        let q = gamma(3.0 / n) * gamma(1.0 + 3.0 / n) / (gamma(1.0 / n) * gamma(1.0 + 5.0 / n));
        let s = self.semi_axes_m * self.semi_axes_m;
        mass_kg * q * DVec3::new(s.y + s.z, s.x + s.z, s.x + s.y)
    }
}

/// Gamma function (Lanczos, g = 7, 9 terms; relative error ~1e-15 for x > 0).
pub fn gamma(x: f64) -> f64 {
    const G: [f64; 9] = [
        0.999_999_999_999_809_9,
        676.520_368_121_885_1,
        -1_259.139_216_722_402_8,
        771.323_428_777_653_1,
        -176.615_029_162_140_6,
        12.507_343_278_686_905,
        -0.138_571_095_265_720_12,
        9.984_369_578_019_572e-6,
        1.505_632_735_149_311_6e-7,
    ];
    if x < 0.5 {
        return std::f64::consts::PI / ((std::f64::consts::PI * x).sin() * gamma(1.0 - x));
    }
    let x = x - 1.0;
    let mut a = G[0];
    let t = x + 7.5;
    for (i, g) in G.iter().enumerate().skip(1) {
        a += g / (x + i as f64);
    }
    (2.0 * std::f64::consts::PI).sqrt() * t.powf(x + 0.5) * (-t).exp() * a
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_posed_box_holds_the_solid_and_is_exact_for_an_ellipsoid() {
        for (k, exponent) in [2.0, 2.0, 4.0, 8.0].into_iter().enumerate() {
            let s = Superellipsoid { semi_axes_m: DVec3::new(0.1, 0.07, 0.12), exponent };
            let q = glam::DQuat::from_euler(glam::EulerRot::XYZ, 0.3 + k as f64, -0.7 * k as f64, 1.1);
            let r = DMat3::from_quat(q);
            let half = s.aabb_half_extents_m(&r);
            for (i, axis) in [DVec3::X, DVec3::Y, DVec3::Z].into_iter().enumerate() {
                for sign in [1.0, -1.0] {
                    let reach = s.support(r.transpose() * (sign * axis));
                    assert!(reach <= half[i] + 1e-12, "degree {exponent}, axis {i}: {reach} beyond {}", half[i]);
                    if exponent == 2.0 {
                        assert!((reach - half[i]).abs() < 1e-12, "ellipsoid: exact");
                    }
                }
            }
        }
    }

    #[test]
    fn the_bounding_radius_holds_every_surface_point_and_is_reached() {
        let mut uniform = crate::sim::test_uniform(0x9e37_79b9_7f4a_7c15);
        for exponent in [2.0, 2.5, 3.22, 4.17, 8.0, 30.0] {
            for axes in [DVec3::new(0.0436, 0.0481, 0.035), DVec3::new(0.0408, 0.0406, 0.139), DVec3::splat(0.05)] {
                let s = Superellipsoid { semi_axes_m: axes, exponent };
                let r = s.bounding_radius_m();
                let mut far: f64 = 0.0;
                for _ in 0..20_000 {
                    let u = DVec3::new(uniform() - 0.5, uniform() - 0.5, uniform() - 0.5);
                    if u == DVec3::ZERO {
                        continue;
                    }
                    // The surface point along u from the centre.
                    let p = u * s.implicit(u).powf(-1.0 / exponent);
                    assert!(p.length() <= r * (1.0 + 1e-12), "degree {exponent}, {axes}: {} beyond {r}", p.length());
                    far = far.max(p.length());
                }
                // Reached: the equality point of the bound lies on the surface.
                let q = 2.0 * exponent / (exponent - 2.0);
                let top = if exponent > 2.0 {
                    let w = DVec3::new(axes.x.powf(q), axes.y.powf(q), axes.z.powf(q));
                    let u = (w / w.element_sum()).powf(1.0 / exponent);
                    (axes * u).length()
                } else {
                    axes.max_element()
                };
                assert!((top - r).abs() <= 1e-12 * r, "degree {exponent}: the bound {r} is not reached ({top})");
                assert!(far > 0.98 * r, "degree {exponent}, {axes}: sampled {far} of {r}");
            }
        }
        // The neck link's corners reach 9.4 mm beyond its largest semi-axis.
        let neck = Superellipsoid { semi_axes_m: DVec3::new(0.0436368, 0.0480845, 0.035), exponent: 4.17 };
        assert!((neck.bounding_radius_m() - 0.0575).abs() < 0.5e-3, "{}", neck.bounding_radius_m());
    }

    #[test]
    fn ellipsoid_support_and_inertia() {
        let s = Superellipsoid { semi_axes_m: DVec3::new(0.1, 0.2, 0.3), exponent: 2.0 };
        assert!((s.support(DVec3::Z) - 0.3).abs() < 1e-12);
        let d = DVec3::new(1.0, 1.0, 1.0).normalize();
        // h(d) = sqrt(Σ a_i² d_i²) for an ellipsoid.
        assert!((s.support(d) - ((0.01 + 0.04 + 0.09) / 3.0f64).sqrt()).abs() < 1e-12);
        let i = s.solid_inertia_kg_m2(2.0);
        assert!((i.x - 2.0 * 0.2 * (0.04 + 0.09)).abs() < 1e-12);
        let v = s.volume_m3();
        assert!((v - 4.0 / 3.0 * std::f64::consts::PI * 0.006).abs() < 1e-12);
    }

    #[test]
    fn general_support_lies_on_surface_and_maximises() {
        let s = Superellipsoid { semi_axes_m: DVec3::new(0.1, 0.05, 0.2), exponent: 4.0 };
        let d = DVec3::new(0.3, -0.5, 0.8).normalize();
        let p = s.support_point(d);
        assert!((s.implicit(p) - 1.0).abs() < 1e-9);
        // No sampled surface point beats it.
        for i in 0..40 {
            for j in 0..40 {
                let th = std::f64::consts::PI * f64::from(i) / 39.0;
                let ph = 2.0 * std::f64::consts::PI * f64::from(j) / 40.0;
                let u = DVec3::new(th.sin() * ph.cos(), th.sin() * ph.sin(), th.cos());
                let r = s.implicit(u).powf(-1.0 / 4.0);
                assert!(d.dot(u * r) <= d.dot(p) + 1e-9);
            }
        }
        // Inertia factor q(4) = 0.274168 (criteria.md 7.3).
        let q4 = gamma(0.75) * gamma(1.75) / (gamma(0.25) * gamma(2.25));
        assert!((q4 - 0.274_168).abs() < 1e-6);
        assert!((gamma(5.0) - 24.0).abs() < 1e-10);
    }
}
