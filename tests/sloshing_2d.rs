//! A moving tank end to end (issue 7 item 5): `examples_dsph/04_Sloshing/CaseSloshingTilt2D`
//! through our gencase, then ISPH with the boundary motion stage. The tank is tilted by 3°
//! about the centre of its floor in 0.2 s (mvrotsinu for a quarter period, then wait) and held.
//!
//! Linear potential theory for the held tank gives two numbers to check, with nothing fitted:
//!
//! * the water settles about the hydrostatic state of the tilted tank, whose centroid lies
//!   `L² tan θ / (12 h)` towards the low side in the tank frame (exact for the trapezoid);
//! * it sloshes about that state at the first natural frequency `ω1² = g k tanh(k h)`,
//!   `k = π / L` (the centroid sees only odd modes, and the third is 9× weaker).
//!
//! `L` and `h` are the particle-filled width and depth (walls sit dp/2 outside the fluid).

use std::path::PathBuf;

use isph::case::Case;
use isph::isph::{setup, CpuIsph};

#[test]
fn tilted_tank_settles_hydrostatically_and_sloshes_at_the_linear_frequency() {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let def = root.join("examples_dsph/04_Sloshing/CaseSloshingTilt2D_Def.xml");
    let out = std::env::temp_dir().join(format!("isph_sloshing2d_{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&out);
    let (path, _) = isph::cli::gencase::generate_case(&def, None, &out).expect("gencase");
    let case = Case::load(&path).expect("load");
    let motion = case.params.motion.clone().expect("the case has a motion");
    let (mut s, _) = CpuIsph::from_case(&case, setup::options_for(&case));
    assert!(
        s.motion.is_some(),
        "the moving tank must get the motion stage"
    );

    let dp = case.dp;
    let nb = s.p.n_bound;
    let nf = s.p.n_fluid();
    let (mut xmin, mut xmax) = (f64::INFINITY, f64::NEG_INFINITY);
    for r in &s.p.pos[nb..] {
        xmin = xmin.min(r[0]);
        xmax = xmax.max(r[0]);
    }
    let l = xmax - xmin + dp;
    let h = nf as f64 * dp * dp / l;
    let xc0 = 0.5 * (xmin + xmax);
    let g = 9.81;
    let theta = 3f64.to_radians();
    let x_eq = -l * l * theta.tan() / (12.0 * h);
    let k = std::f64::consts::PI / l;
    let w1 = (g * k * (k * h).tanh()).sqrt();

    let t_release = 0.2;
    let mut series: Vec<(f64, f64)> = Vec::new();
    while s.time < 3.0 - 1e-9 {
        let dt = s.next_dt();
        s.step(dt).expect("step");
        let back = motion.transform(0, s.time).inverse();
        let mut sx = 0.0;
        for r in &s.p.pos[nb..] {
            let q = back.apply(r);
            assert!(
                q[0] > -0.5 * dp && q[0] < 0.4 + 0.5 * dp && q[2] > -0.5 * dp,
                "fluid left the tank at {q:?} (tank frame), t = {}",
                s.time
            );
            sx += q[0];
        }
        series.push((s.time, sx / nf as f64 - xc0));
    }
    assert_eq!(
        s.p.n_fluid(),
        nf,
        "no fluid may leave the closed-bottom tank"
    );

    // Least-squares fit x(t) = c + a cos ωt + b sin ωt after the release, scanning ω.
    let pts: Vec<(f64, f64)> = series
        .iter()
        .copied()
        .filter(|(t, _)| *t > t_release + 0.1)
        .collect();
    let fit = |w: f64| -> (f64, f64) {
        let mut m = [[0.0f64; 3]; 3];
        let mut rhs = [0.0f64; 3];
        for &(t, x) in &pts {
            let f = [1.0, (w * t).cos(), (w * t).sin()];
            for i in 0..3 {
                rhs[i] += f[i] * x;
                for j in 0..3 {
                    m[i][j] += f[i] * f[j];
                }
            }
        }
        let c = solve3(m, rhs);
        let res: f64 = pts
            .iter()
            .map(|&(t, x)| {
                let e = x - c[0] - c[1] * (w * t).cos() - c[2] * (w * t).sin();
                e * e
            })
            .sum();
        (res, c[0])
    };
    let (mut best, mut best_w, mut best_c) = (f64::INFINITY, 0.0, 0.0);
    for i in 0..=2000 {
        let w = w1 * (0.5 + i as f64 * 0.0005);
        let (r, c) = fit(w);
        if r < best {
            (best, best_w, best_c) = (r, w, c);
        }
    }
    let amp = pts.iter().map(|p| (p.1 - best_c).abs()).fold(0.0, f64::max);
    eprintln!(
        "L = {l:.4} m, h = {h:.4} m: sloshing ω = {best_w:.4} rad/s (linear theory {w1:.4}, \
         {:+.2} %), mean centroid {:.3} mm (hydrostatic {:.3} mm, {:+.1} %), amplitude {:.2} mm",
        100.0 * (best_w / w1 - 1.0),
        1e3 * best_c,
        1e3 * x_eq,
        100.0 * (best_c / x_eq - 1.0),
        1e3 * amp
    );
    // The sloshing must be there to be measured (an impulsive tilt excites it at the size of
    // the offset).
    assert!(
        amp > 0.2 * x_eq.abs(),
        "no sloshing to measure: {amp:.2e} m"
    );
    // 5 %: the frequency of a resolved SPH standing wave is within ~2 % of linear theory at
    // 10 particles per depth, and the finite amplitude (A/h ≈ 0.05) shifts it by < 1 %; a
    // wrong tilt sense, a wall that lags its tank or the wrong axis would move it far more.
    assert!(
        (best_w / w1 - 1.0).abs() < 0.05,
        "sloshing frequency {best_w:.4} rad/s vs linear theory {w1:.4}"
    );
    // 15 % of the offset (1 mm): the surface of a 10-row column can only tilt by whole
    // particles (the hydrostatic rise at the walls is 1 dp), and the fit's constant also
    // absorbs the slow decay.
    assert!(
        (best_c - x_eq).abs() < 0.15 * x_eq.abs(),
        "mean centroid {best_c:.5} m vs hydrostatic {x_eq:.5} m"
    );
    let _ = std::fs::remove_dir_all(&out);
}

fn solve3(mut m: [[f64; 3]; 3], mut b: [f64; 3]) -> [f64; 3] {
    for c in 0..3 {
        let p = (c..3)
            .max_by(|&i, &j| m[i][c].abs().total_cmp(&m[j][c].abs()))
            .unwrap();
        m.swap(c, p);
        b.swap(c, p);
        for r in c + 1..3 {
            let f = m[r][c] / m[c][c];
            let pivot = m[c];
            for (x, y) in m[r].iter_mut().zip(pivot).skip(c) {
                *x -= f * y;
            }
            b[r] -= f * b[c];
        }
    }
    let mut x = [0.0; 3];
    for c in (0..3).rev() {
        x[c] = (b[c] - (c + 1..3).map(|k| m[c][k] * x[k]).sum::<f64>()) / m[c][c];
    }
    x
}

/// The WCSPH mode moves the same tank kinematically (DualSPHysics): after 0.6 s (the tilt and
/// 0.4 s of holding) every tank particle is where the motion puts it, no fluid has left, and the
/// water has run towards the low side (the hydrostatic offset is −6.6 mm; at 0.6 s, half a
/// sloshing period after the tilt, the centroid is past it, so only the sign and the size of the
/// order are checked: the wrong tilt sense would give the opposite sign).
#[test]
fn wcsph_moves_the_tank_kinematically() {
    wcsph_tilt(1);
}

/// The same with mDBC (`-mdbc`): the generated dummy layers follow the tank, and so do the
/// wall normals the ghost nodes are mirrored along (the floor's turns by the tilt).
#[test]
fn wcsph_mdbc_moves_the_tank_and_its_normals() {
    wcsph_tilt(2);
}

fn wcsph_tilt(boundary: u32) {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let def = root.join("examples_dsph/04_Sloshing/CaseSloshingTilt2D_Def.xml");
    let out = std::env::temp_dir().join(format!(
        "isph_sloshing2d_wc{boundary}_{}",
        std::process::id()
    ));
    let _ = std::fs::remove_dir_all(&out);
    let (path, _) = isph::cli::gencase::generate_case(&def, None, &out).expect("gencase");
    let mut case = Case::load(&path).expect("load");
    case.params.boundary = boundary;
    let motion = case.params.motion.clone().unwrap();
    let mut s =
        isph::wcsph::CpuWcsph::from_case(&case, isph::wcsph::options_for(&case)).expect("wcsph");
    let nb = s.p.n_bound;
    let ncb = s.p.n_case_bound;
    assert_eq!(
        boundary == 2,
        nb > ncb,
        "mDBC completes the one-layer walls"
    );
    let start: Vec<[f64; 3]> = s.p.pos[..nb].to_vec();
    let floor = (0..ncb)
        .find(|&i| (case.pos[i][0] - 0.2).abs() < 1e-6 && case.pos[i][2].abs() < 1e-6)
        .expect("a floor particle at x = 0.2");
    let nf = s.p.n_fluid();
    let x0: f64 = s.p.pos[nb..].iter().map(|r| r[0]).sum::<f64>() / nf as f64;
    while s.time < 0.6 {
        let dt = s.next_dt();
        s.step(dt).expect("step");
    }
    let m = motion.transform(0, s.time);
    for (i, (r, r0)) in s.p.pos.iter().zip(&start).enumerate() {
        let want = m.apply(r0);
        let d = (0..3).map(|a| (r[a] - want[a]).abs()).fold(0.0, f64::max);
        assert!(d < 1e-9, "tank particle {i} is {d:.2e} m off its motion");
    }
    assert_eq!(s.p.n_fluid(), nf);
    let back = m.inverse();
    let xc: f64 = s.p.pos[nb..].iter().map(|r| back.apply(r)[0]).sum::<f64>() / nf as f64 - x0;
    eprintln!(
        "WCSPH centroid shift at t = {:.3} s: {:.2} mm",
        s.time,
        1e3 * xc
    );
    assert!(xc < -1e-3 && xc > -30e-3, "centroid shift {xc}");
    if boundary == 2 {
        let want = m.rotate(&[0.0, 0.0, 1.0]);
        let got = s.p.wall_normal[floor];
        let d = (0..3).map(|a| (got[a] - want[a]).abs()).fold(0.0, f64::max);
        assert!(d < 1e-9, "floor normal {got:?}, the tank's {want:?}");
    }
    let _ = std::fs::remove_dir_all(&out);
}

/// `isph run -wcsph -mdbc` end to end on the one-layer tank: Run.out names mDBC, its inferred
/// normals and the dummy layers it added; the Part files hold the case's particles only;
/// `-mdbc_noslip` names its slip mode, and a slip mode DualSPHysics does not have is refused.
#[test]
fn wcsph_mdbc_run_logs_its_walls_and_writes_the_case_particles() {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let def = root.join("examples_dsph/04_Sloshing/CaseSloshingTilt2D_Def.xml");
    let dir = std::env::temp_dir().join(format!("isph_sloshing2d_mdbc_run_{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let (path, _) = isph::cli::gencase::generate_case(&def, None, &dir).expect("gencase");
    let np = Case::load(&path).expect("load").pos.len();
    let mut cfg = isph::run::RunConfig::new(&path, &dir.join("out"));
    cfg.quiet = true;
    cfg.progress = false;
    cfg.nsteps = Some(3);
    cfg.wcsph = true;
    cfg.wcsph_overrides.boundary = Some((2, 1));
    isph::run::run(&cfg).expect("run");
    let log = std::fs::read_to_string(dir.join("out/Run.out")).expect("Run.out");
    assert!(log.contains("Boundary=\"mDBC\""), "{log}");
    assert!(log.contains("mDBC-Normals=\"inferred"), "{log}");
    let dummies: usize = log
        .lines()
        .find_map(|l| l.trim().strip_prefix("mDBC-WallDummies="))
        .and_then(|v| v.split_whitespace().next())
        .map(|v| v.replace(',', "").parse().expect("a count"))
        .expect("mDBC-WallDummies in Run.out");
    assert!(dummies > 0, "a one-layer tank needs dummy layers");
    let (_, parts) = isph::io::read_part(&dir.join("out/data/Part_0000.bi4")).unwrap();
    assert_eq!(
        parts.idp.len(),
        np,
        "Part files hold the case's particles only"
    );
    cfg.wcsph_overrides.boundary = Some((2, 2));
    isph::run::run(&cfg).expect("no-slip run");
    let log = std::fs::read_to_string(dir.join("out/Run.out")).expect("Run.out");
    assert!(log.contains("SlipMode=\"No-slip\""), "{log}");
    cfg.wcsph_overrides.boundary = Some((2, 4));
    let err = isph::run::run(&cfg).expect_err("SlipMode=4 does not exist");
    assert!(err.to_string().contains("SlipMode=4"), "{err}");
    let _ = std::fs::remove_dir_all(&dir);
}
