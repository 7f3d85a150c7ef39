// Stage 2 (spec §4.6; CpuIsph::assemble_ppe): one invocation per row, gather-style, into the
// CSR structure of the neighbour lists (diagonal last). Entries outside the kernel support are
// stored as explicit zeros.
//  wall b:  p_b − Σ_f (V_f W_bf / s_b) p_f = Σ_f (V_f W_bf / s_b) ρ0 (g − a_b)·(r_b − r_f)
//  free surface (D_i ≤ threshold): p_i = 0
//  fluid:   Σ_j c_ij (p_i − p_j) = −(ρ0 dp²/2) (∇·u*)_i / Δt,
//           c_ij = −V_j τ_i F̃_ij dp²,  F̃ = F′r²/(r²+η²) [+ (L_i ∇W_ij)·S_i, Schwaiger],
//           (∇·u*)_i = Σ_j V_j (u*_j − u*_i)·(L_i ∇W_ij)
//           [− (ρ0 dp²/2) α (1 − σ_i/σ0)/Δt², σ_i = Σ_j V_j W_ij: -isph_densrc]
@group(0) @binding(1) var<storage, read> pos_s: array<Pos>;
@group(0) @binding(2) var<storage, read> ustar: array<vec4<f32>>;
@group(0) @binding(3) var<storage, read> bsw: array<vec4<f32>>;
@group(0) @binding(4) var<storage, read> fsw: array<FluidOut>;
@group(0) @binding(5) var<storage, read> wall_acc: array<vec4<f32>>;
@group(0) @binding(6) var<storage, read> row_start: array<u32>;
@group(0) @binding(7) var<storage, read> cols: chunked<u32>;
@group(0) @binding(8) var<storage, read_write> vals: chunked<f32>;
@group(0) @binding(9) var<storage, read_write> rhs: array<f32>;

fn apply_l(f: FluidOut, v: vec3<f32>) -> vec3<f32> {
    return vec3<f32>(f.l0.x * v.x + f.l0.y * v.y + f.l0.z * v.z,
                     f.l0.y * v.x + f.l0.w * v.y + f.l1.x * v.z,
                     f.l0.z * v.x + f.l1.x * v.y + f.l1.y * v.z);
}

@compute @workgroup_size(256)
fn main(@builtin(workgroup_id) wid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>,
        @builtin(local_invocation_id) lid: vec3<u32>) {
    let i = flat_id(wid, nwg, lid);
    if (i >= P.n) { return; }
    let a = row_start[i];
    let e = row_start[i + 1u] - 1u;
    let pi = pos_s[i];
    let g = vec3<f32>(P.gx, P.gy, P.gz);
    if (i < P.nb) {
        let s = bsw[i].w;
        let ga = g - wall_acc[i].xyz;
        var acc = 0.0;
        for (var k = a; k < e; k++) {
            let j = cols_at(k);
            var v = 0.0;
            if (s > 0.0 && j >= P.nb) {
                let d = rij(pi, pos_s[j]);
                let r2 = dot(d, d);
                if (r2 < P.support2) {
                    let w = P.vol_f * kw(sqrt(r2)) / s;
                    v = -w;
                    acc += w * P.rho0 * dot(ga, d);
                }
            }
            vals_set(k, v);
        }
        vals_set(e, 1.0);
        rhs[i] = select(0.0, acc, s > 0.0);
        return;
    }
    let fi = fsw[i];
    if (is_surface(fi)) {
        for (var k = a; k < e; k++) { vals_set(k, 0.0); }
        vals_set(e, 1.0);
        rhs[i] = 0.0;
        return;
    }
    let tau = select(1.0, fi.l1.w, P.schwaiger != 0u);
    let ui = ustar[i].xyz;
    var diag = 0.0;
    var div = 0.0;
    // σ_i = Σ_j V_j W_ij over every neighbour (dry walls too) and i itself, as kernel_sum.
    var sigma = P.vol_f * kw(0.0);
    for (var k = a; k < e; k++) {
        let j = cols_at(k);
        let d = rij(pi, pos_s[j]);
        let r2 = dot(d, d);
        var v = 0.0;
        if (r2 < P.support2 && r2 >= 1e-18) {
            let vj = vol(j);
            sigma += vj * kw(sqrt(r2));
            let fp = kfp(sqrt(r2));
            let gw = apply_l(fi, fp * d);
            var f = fp * r2 / (r2 + P.eta2);
            if (P.schwaiger != 0u) { f += dot(gw, fi.sg.xyz); }
            let c = -vj * tau * f * P.dp2;
            diag += c;
            v = -c;
            div += vj * dot(ustar[j].xyz - ui, gw);
        }
        vals_set(k, v);
    }
    vals_set(e, diag);
    var b = -0.5 * P.rho0 * P.dp2 * div / P.dt;
    // Density invariance on full supports only (not in the band under a free surface).
    if (P.dens_alpha > 0.0 && (P.enclosed != 0u || fi.l1.z >= P.band)) {
        b -= 0.5 * P.rho0 * P.dp2 * P.dens_alpha * (1.0 - sigma / P.sigma0) / P.dens_dt2;
    }
    rhs[i] = b;
}
