// Shared declarations, prepended to every stage shader (WGSL has no #include).
//
// Positions are stored cell-relative (spec/isph.md §10): an integer cell `c` of edge `cell`
// (= the neighbour search radius) on a grid anchored at the domain minimum, plus an f32 offset
// `o` ∈ [0, cell). r_ij = (c_i − c_j)·cell + (o_i − o_j) keeps f32's relative precision of
// the *offsets* (≈ 6e-8 · cell), independent of the domain size.

struct Params {
    n: u32, nb: u32, dim2: u32, kind: u32,          // kind: 0 Wendland C2, 1 cubic spline
    h: f32, alpha: f32, support2: f32, cell: f32,   // alpha = α_d (already / h^d)
    rad2: f32, vol_b: f32, vol_f: f32, nu: f32,
    nu_b: f32, eta2: f32, rho0: f32, dp2: f32,
    gx: f32, gy: f32, gz: f32, dt: f32,
    fs_thr: f32, slip: u32, schwaiger: u32, wall_nonneg: u32,
    dimx: u32, dimy: u32, dimz: u32, ncells: u32,
    tensile_r: f32, tensile_n: u32, w_dp: f32, shift_kind: u32,   // 0 none, 1 C_s h², 2 Lind
    shift_coef: f32, shift_cap: f32, band: f32, use_shift: u32,
    lenx: f32, leny: f32, lenz: f32, wet_walls: u32, // domain extent (grid coordinates)
    upx: f32, upy: f32, upz: f32, clamp2: f32,      // unit vector against g; wall clamp reach²
    wall_clamp: u32, enclosed: u32, per: u32, dens_alpha: f32, // per: periodic axes, bits x 1 y 2 z 4
    // A periodic length as whole cells plus the rest in [0, cell): nl·cell + rl (spec §4.6).
    // sigma0: the density-invariance source's reference kernel sum (0 when α = 0).
    nlx: i32, nly: i32, nlz: i32, sigma0: f32,
    rlx: f32, rly: f32, rlz: f32, dens_dt2: f32, // the density source's Δt·max(Δt, Δt_allowed)
    scan: u32, spray: f32, peak: u32, wall_src: u32, // Marrone et al.'s surface scan on, its
                                                    // spray bound on D; the truncated-peak gradient on;
                                                    // walls' own velocity in the PPE source
};

struct Pos { o: vec3<f32>, _p: f32, c: vec3<i32>, _q: i32 };

// The fluid sweep's output per particle (shaders/fluid_sweep.wgsl says what each lane holds):
// L_i in l0 and l1.xy, D_i in l1.z, τ_i in l1.w, S_i and two flags in sg, a_visc and the
// surface-scan flag in av.
struct FluidOut { l0: vec4<f32>, l1: vec4<f32>, sg: vec4<f32>, av: vec4<f32> };

// The fluid sweep's flags in sg.w: bit 0 L_i corrects, bit 1 the surface cuts the support.
fn corrected(f: FluidOut) -> bool { return (u32(f.sg.w) & 1u) != 0u; }
fn truncated(f: FluidOut) -> bool { return (u32(f.sg.w) & 2u) != 0u; }

// The factor on a fluid particle's viscous sum (isph::step::visc_tau_factor): τ clamped below
// the free surface with the Schwaiger Laplacian, else 1.
fn visc_tau_factor(dv: f32, scanned_surface: bool, tau: f32) -> f32 {
    if (P.schwaiger != 0u && dv > P.fs_thr && !scanned_surface) {
        return clamp(tau, VISC_TAU_MIN, VISC_TAU_MAX);
    }
    return 1.0;
}

// A Dirichlet (p = 0) particle: D_i ≤ FS or found by the umbrella scan, never in an enclosed
// flow (CpuIsph::is_free_surface).
fn is_surface(f: FluidOut) -> bool {
    return P.enclosed == 0u && (f.l1.z <= P.fs_thr || f.av.w != 0.0);
}

// A wall particle's prescribed velocity and its unit normal towards the fluid (static).
struct Wall { v: vec4<f32>, n: vec4<f32> };

// Removes the part of u that moves towards a wall of normal n moving at vw (CpuIsph's
// clamp_towards_wall, spec §4.8).
fn clamp_towards_wall(u: vec3<f32>, vw: vec3<f32>, n: vec3<f32>) -> vec3<f32> {
    let w = dot(u - vw, n);
    if (w < 0.0) { return u - w * n; }
    return u;
}

@group(0) @binding(0) var<uniform> P: Params;

const WG: u32 = 256u;

// Flat invocation index for 1-D work split over a 2-D dispatch (> 65535 workgroups).
fn flat_id(wid: vec3<u32>, nwg: vec3<u32>, lid: vec3<u32>) -> u32 {
    return (wid.y * nwg.x + wid.x) * WG + lid.x;
}

// r_i − r_j between the nearest images (sph::periodic::Periodic::rij). On a periodic axis the
// length is subtracted as its whole cells from the cell difference and its rest from the
// offset difference, so the result keeps the offsets' precision however long the domain is.
fn rij(a: Pos, b: Pos) -> vec3<f32> {
    var dc = a.c - b.c;
    var d_o = a.o - b.o;
    if (P.per != 0u) {
        let nl = vec3<i32>(P.nlx, P.nly, P.nlz);
        let rl = vec3<f32>(P.rlx, P.rly, P.rlz);
        let half = 0.5 * (vec3<f32>(nl) * P.cell + rl);
        let d = vec3<f32>(dc) * P.cell + d_o;
        for (var k = 0u; k < 3u; k++) {
            if ((P.per & (1u << k)) == 0u) { continue; }
            if (d[k] > half[k]) {
                dc[k] -= nl[k];
                d_o[k] -= rl[k];
            } else if (d[k] < -half[k]) {
                dc[k] += nl[k];
                d_o[k] += rl[k];
            }
        }
    }
    return vec3<f32>(dc) * P.cell + d_o;
}

// Moves a position's offset back into [0, cell) by changing its integer cell.
fn renorm(p: Pos) -> Pos {
    var q = p;
    let k = floor(p.o / P.cell);
    q.c = p.c + vec3<i32>(k);
    q.o = p.o - k * P.cell;
    return q;
}

// A renormalised fluid position that left the domain through a periodic face, moved back in
// by the periodic length (sph::periodic::Periodic::wrap: at most once per axis and step).
fn wrap(p: Pos) -> Pos {
    if (P.per == 0u) { return p; }
    var q = p;
    let nl = vec3<i32>(P.nlx, P.nly, P.nlz);
    let rl = vec3<f32>(P.rlx, P.rly, P.rlz);
    for (var k = 0u; k < 3u; k++) {
        if ((P.per & (1u << k)) == 0u) { continue; }
        if (q.c[k] > nl[k] || (q.c[k] == nl[k] && q.o[k] >= rl[k])) {
            q.c[k] -= nl[k];
            q.o[k] -= rl[k];
        } else if (q.c[k] < 0) {
            q.c[k] += nl[k];
            q.o[k] += rl[k];
        }
    }
    return renorm(q);
}

// Kernel value W(r) (spec §2.1).
fn kw(r: f32) -> f32 {
    let q = r / P.h;
    if (q >= 2.0) { return 0.0; }
    if (P.kind == 0u) {
        let t = 1.0 - 0.5 * q;
        let t2 = t * t;
        return P.alpha * (1.0 + 2.0 * q) * t2 * t2;
    }
    if (q < 1.0) { return P.alpha * (1.0 - 1.5 * q * q + 0.75 * q * q * q); }
    let t = 2.0 - q;
    return P.alpha * 0.25 * t * t * t;
}

// Gradient factor F′(r) = (1/r) dW/dr, so ∇_i W_ij = F′ r_ij.
fn kfp(r: f32) -> f32 {
    let q = r / P.h;
    if (q >= 2.0) { return 0.0; }
    let h2 = P.h * P.h;
    if (P.kind == 0u) {
        let t = 1.0 - 0.5 * q;
        return -5.0 * P.alpha / h2 * t * t * t;
    }
    if (q < 1.0) { return P.alpha / h2 * (-3.0 + 2.25 * q); }
    let t = 2.0 - q;
    return -0.75 * P.alpha / h2 * t * t / q;
}

// Volume and viscosity of neighbour j (index ranges decide the role: [walls | fluid]).
fn vol(j: u32) -> f32 { return select(P.vol_f, P.vol_b, j < P.nb); }
