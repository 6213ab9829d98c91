//! Contact wrenches: each contact's friction cone as edge forces of unit normal magnitude, with
//! torques about the centre of mass scaled by a characteristic length, so forces and torques
//! are comparable in the 6-D grasp wrench space.

/// A point contact on the object: position and unit normal pointing out of the object.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Contact {
    /// Contact point, metres.
    pub point: [f64; 3],
    /// Unit normal, pointing out of the object.
    pub normal: [f64; 3],
}

/// How the friction cone and optional torsional friction are discretised.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ConeModel {
    /// Edges per friction cone.
    pub edges: usize,
    /// Soft-finger contacts: torsional friction torque per unit normal force, metres
    /// (friction times contact patch radius, as the simulator's `physics.torsion_m`); 0 for
    /// point contacts.
    pub torsion_m: f64,
}

fn dot(a: &[f64; 3], b: &[f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

fn cross(a: &[f64; 3], b: &[f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

fn normalised(v: [f64; 3]) -> [f64; 3] {
    let n = dot(&v, &v).sqrt();
    v.map(|c| c / n)
}

/// Two unit tangents completing `n` to a right-handed frame.
pub fn tangents(n: &[f64; 3]) -> ([f64; 3], [f64; 3]) {
    let helper = if n[0].abs() < 0.9 {
        [1.0, 0.0, 0.0]
    } else {
        [0.0, 1.0, 0.0]
    };
    let t1 = normalised(cross(n, &helper));
    let t2 = cross(n, &t1);
    (t1, t2)
}

fn wrench(force: &[f64; 3], point: &[f64; 3], com: &[f64; 3], length: f64) -> [f64; 6] {
    let r = [point[0] - com[0], point[1] - com[1], point[2] - com[2]];
    let t = cross(&r, force);
    [
        force[0],
        force[1],
        force[2],
        t[0] / length,
        t[1] / length,
        t[2] / length,
    ]
}

/// The wrenches of every contact's cone edges (and torsional wrenches for soft fingers). The
/// applied force pushes into the object, along -normal.
pub fn grasp_wrenches(
    contacts: &[Contact],
    friction: &[f64],
    com: &[f64; 3],
    length: f64,
    cone: &ConeModel,
) -> Vec<[f64; 6]> {
    let mut out = Vec::with_capacity(contacts.len() * (cone.edges + 2));
    for (c, &mu) in contacts.iter().zip(friction) {
        let inward = c.normal.map(|v| -v);
        let (t1, t2) = tangents(&inward);
        for k in 0..cone.edges {
            let a = std::f64::consts::TAU * k as f64 / cone.edges as f64;
            let (s, co) = a.sin_cos();
            let f = [0, 1, 2].map(|i| inward[i] + mu * (co * t1[i] + s * t2[i]));
            out.push(wrench(&f, &c.point, com, length));
        }
        if cone.torsion_m > 0.0 {
            let torsion = cone.torsion_m;
            let base = wrench(&inward, &c.point, com, length);
            for sign in [1.0, -1.0] {
                let mut w = base;
                for i in 0..3 {
                    w[3 + i] += sign * torsion * inward[i] / length;
                }
                out.push(w);
            }
        }
    }
    out
}
