// Stage 1c (spec §4.3; CpuIsph::fluid_sweep) at r*, for every fluid particle i:
//   D_i   = −Σ_j V_j F′_ij r_ij²                         (position divergence, §2.3)
//   M_i   = −Σ_j V_j F′_ij r_ij ⊗ r_ij,  L_i = M_i⁻¹     (identity when eig ∉ [0.2, 5], §2.4)
//   a_i   = Σ_j 2 ν_j V_j F_ij (u_i − u_j),  F_ij = F′ r² / (r² + η²)   (Morris viscosity,
//           times τ_i ∈ [VISC_TAU_MIN, VISC_TAU_MAX] below the free surface with the
//           Schwaiger Laplacian; the CPU's constants, prepended by the host)
//   S_i   = Σ_j V_j F′_ij r_ij,   τ_i = −(1/d) Σ_c 1 / (Σ_j V_j F_ij r_c²)  (Schwaiger)
//   sg.w  = corrected flag + 2 if λ_min(M_i) ≤ SCAN_LAMBDA (a support the surface cuts)
//   av.w  = 1 for a surface particle the divergence test misses (D_i > FS) and Marrone et
//           al.'s umbrella scan finds (isph::free_surface; entry point `scan`, after every
//           D is known): λ_min(M_i) ≤ SCAN_LAMBDA and no neighbour but spray in the umbrella
//           of the outward normal −L_i S_i
// Walls see the boundary sweep's velocity; only wet walls count in D_i (the wet-wall
// indicator), walls without fluid in reach (s_b = 0) only in the viscous term.

@group(0) @binding(1) var<storage, read> pos_s: array<Pos>;
@group(0) @binding(2) var<storage, read> vel: array<vec4<f32>>;
@group(0) @binding(3) var<storage, read> bsw: array<vec4<f32>>;
@group(0) @binding(4) var<storage, read> row_start: array<u32>;
@group(0) @binding(5) var<storage, read> cols: chunked<u32>;
@group(0) @binding(6) var<storage, read_write> fsw: array<FluidOut>;
@group(0) @binding(7) var<storage, read> wet: array<u32>;

// Whether x_j (r = x_j − x_i) lies in the umbrella of normal n (free_surface::in_umbrella):
// the 90° cone from x_i out to √2 h, then the sphere of radius h about x_i + h n.
fn in_umbrella(r: vec3<f32>, n: vec3<f32>) -> bool {
    let d = r - P.h * n;
    if (dot(r, r) >= 2.0 * P.h * P.h) { return dot(d, d) < P.h * P.h; }
    let a = dot(d, n);
    return abs(a) + length(d - a * n) < P.h;
}

// Smallest and largest eigenvalue of the symmetric [[a b c][b d e][c e f]] (2-D: x–z block).
fn eig_bounds(m: array<f32, 6>) -> vec2<f32> {
    let a = m[0]; let b = m[1]; let c = m[2]; let d = m[3]; let e = m[4]; let f = m[5];
    if (P.dim2 != 0u) {
        let tr = a + f;
        let disc = sqrt((a - f) * (a - f) * 0.25 + c * c);
        return vec2<f32>(0.5 * tr - disc, 0.5 * tr + disc);
    }
    let p1 = b * b + c * c + e * e;
    if (p1 < 1e-30) { return vec2<f32>(min(a, min(d, f)), max(a, max(d, f))); }
    let q = (a + d + f) / 3.0;
    let p2 = (a - q) * (a - q) + (d - q) * (d - q) + (f - q) * (f - q) + 2.0 * p1;
    let p = sqrt(p2 / 6.0);
    let ip = 1.0 / p;
    let ba = (a - q) * ip; let bd = (d - q) * ip; let bf = (f - q) * ip;
    let bb = b * ip; let bc = c * ip; let be = e * ip;
    let det_b = ba * (bd * bf - be * be) - bb * (bb * bf - be * bc) + bc * (bb * be - bd * bc);
    let r = clamp(det_b / 2.0, -1.0, 1.0);
    let phi = acos(r) / 3.0;
    return vec2<f32>(q + 2.0 * p * cos(phi + 2.0943951023931953), q + 2.0 * p * cos(phi));
}

@compute @workgroup_size(256)
fn main(@builtin(workgroup_id) wid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>,
        @builtin(local_invocation_id) lid: vec3<u32>) {
    let i = flat_id(wid, nwg, lid);
    if (i >= P.n) { return; }
    if (i < P.nb) {
        fsw[i] = FluidOut(vec4<f32>(1.0, 0.0, 0.0, 1.0), vec4<f32>(0.0, 1.0, 0.0, 1.0),
                          vec4<f32>(0.0), vec4<f32>(0.0));
        return;
    }
    let pi = pos_s[i];
    let ui = vel[i].xyz;
    var dv = 0.0;
    var m = array<f32, 6>(0.0, 0.0, 0.0, 0.0, 0.0, 0.0);
    var av = vec3<f32>(0.0);
    var sg = vec3<f32>(0.0);
    var fr2 = vec3<f32>(0.0);
    let e = row_start[i + 1u] - 1u;
    for (var k = row_start[i]; k < e; k++) {
        let j = cols_at(k);
        let d = rij(pi, pos_s[j]);
        let r2 = dot(d, d);
        if (r2 >= P.support2 || r2 < 1e-18) { continue; }
        let fp = kfp(sqrt(r2));
        let vj = vol(j);
        let nuj = select(P.nu, P.nu_b, j < P.nb);
        let f = fp * r2 / (r2 + P.eta2);
        if (nuj > 0.0) {
            var uj = vel[j].xyz;
            if (j < P.nb) { uj = bsw[j].xyz; }
            av += 2.0 * nuj * vj * f * (ui - uj);
        }
        if (j < P.nb && bsw[j].w <= 0.0) { continue; }
        if (j >= P.nb || wet[j] != 0u) { dv -= vj * fp * r2; }
        let w = -vj * fp;
        m[0] += w * d.x * d.x; m[1] += w * d.x * d.y; m[2] += w * d.x * d.z;
        m[3] += w * d.y * d.y; m[4] += w * d.y * d.z; m[5] += w * d.z * d.z;
        sg += vj * fp * d;
        fr2 += vj * f * d * d;
    }
    // L = M⁻¹ with the CPU's guard (isph::correction::invert).
    if (P.dim2 != 0u) { m[1] = 0.0; m[3] = 1.0; m[4] = 0.0; }
    let eb = eig_bounds(m);
    var l0 = vec4<f32>(1.0, 0.0, 0.0, 1.0);
    var l1 = vec2<f32>(0.0, 1.0);
    var ok = 0.0;
    if (eb.x >= 0.2 && eb.y <= 5.0) {
        let a = m[0]; let b = m[1]; let c = m[2]; let dd = m[3]; let ee = m[4]; let ff = m[5];
        let c00 = dd * ff - ee * ee;
        let c01 = c * ee - b * ff;
        let c02 = b * ee - c * dd;
        let c11 = a * ff - c * c;
        let c12 = b * c - a * ee;
        let c22 = a * dd - b * b;
        let det = a * c00 + b * c01 + c * c02;
        if (abs(det) >= 1e-3) {
            let inv = 1.0 / det;
            l0 = vec4<f32>(c00, c01, c02, c11) * inv;
            l1 = vec2<f32>(c12, c22) * inv;
            ok = 1.0;
        }
    }
    // Schwaiger's τ over the active axes (x, z in 2-D).
    var ts = 0.0;
    var na = 0.0;
    for (var a = 0u; a < 3u; a++) {
        if (P.dim2 != 0u && a == 1u) { continue; }
        let v = fr2[a];
        ts += select(-1.0, 1.0 / v, v < 0.0);
        na += 1.0;
    }
    let tau = -ts / na;
    // sg.w: bit 0 the corrected flag, bit 1 a support the surface cuts (λ_min ≤ SCAN_LAMBDA).
    let flags = ok + select(0.0, 2.0, eb.x <= SCAN_LAMBDA);
    fsw[i] = FluidOut(l0, vec4<f32>(l1, dv, tau), vec4<f32>(sg, flags), vec4<f32>(av, 0.0));
}

// Second pass, once every particle's D is known (CpuIsph::fluid_sweep): the umbrella scan, in
// which spray (D_j ≤ P.spray) does not count (isph::free_surface), then τ on a_visc.
@compute @workgroup_size(256)
fn scan(@builtin(workgroup_id) wid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>,
        @builtin(local_invocation_id) lid: vec3<u32>) {
    let i = flat_id(wid, nwg, lid);
    if (i >= P.n || i < P.nb) { return; }
    let fi = fsw[i];
    let dv = fi.l1.z;
    let l0 = fi.l0;
    let l1 = fi.l1.xy;
    let sg = fi.sg.xyz;
    var surf = 0.0;
    if (P.scan != 0u && P.enclosed == 0u && dv > P.fs_thr && truncated(fi)) {
        var nv = -vec3<f32>(l0.x * sg.x + l0.y * sg.y + l0.z * sg.z,
                            l0.y * sg.x + l0.w * sg.y + l1.x * sg.z,
                            l0.z * sg.x + l1.x * sg.y + l1.y * sg.z);
        if (P.dim2 != 0u) { nv.y = 0.0; }
        let len = length(nv);
        if (len > 1e-12 * (1.0 + length(sg))) {
            let nrm = nv / len;
            let pi = pos_s[i];
            var empty = true;
            let e = row_start[i + 1u] - 1u;
            for (var k = row_start[i]; k < e; k++) {
                let j = cols_at(k);
                if (j == i) { continue; }
                if (j < P.nb && (bsw[j].w <= 0.0 || wet[j] == 0u)) { continue; }
                if (j >= P.nb && fsw[j].l1.z <= P.spray) { continue; }
                let r = rij(pos_s[j], pi);
                if (dot(r, r) < P.support2 && in_umbrella(r, nrm)) { empty = false; break; }
            }
            if (empty) { surf = 1.0; }
        }
    }
    let t = visc_tau_factor(dv, surf != 0.0, fi.l1.w);
    fsw[i].av = vec4<f32>(fi.av.xyz * t, surf);
}
