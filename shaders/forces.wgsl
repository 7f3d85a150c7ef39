// Force of the fluid on each wall particle b, after the PPE solve at r* (CpuIsph::block_forces,
// summed per wall particle over its fluid neighbours f instead of per fluid particle over its
// walls: the same pairs). With r_fb = r_f − r_b:
//   pressure  Σ_f V_f V_b (p_f + p_b) F′_fb r_fb            (wet walls only, s_b > 0)
//   viscous  −Σ_f m_f 2 ν_b V_b F′_fb r²/(r² + η²) (u_f − u_seen,b) · t_f
// where t_f is the factor the fluid sweep put on f's own viscous sum (visc_tau_factor: τ_f
// clamped below the free surface), so the body feels the reaction of what the fluid felt;
// also the geometric sum Σ_f V_f V_b F′_fb r_fb (wet walls only), which a constant pressure c
// multiplies by 2c: in enclosed flows the host measures each body's pressures from its wet
// particles' mean (the .w components carry p_b and the wet flag) and subtracts 2·level·Σ.
// The host adds these up per moving body in f64.
@group(0) @binding(1) var<storage, read> pos_s: array<Pos>;
@group(0) @binding(2) var<storage, read> vel: array<vec4<f32>>;
@group(0) @binding(3) var<storage, read> bsw: array<vec4<f32>>;
@group(0) @binding(4) var<storage, read> press: array<f32>;
@group(0) @binding(5) var<storage, read> row_start: array<u32>;
@group(0) @binding(6) var<storage, read> cols: chunked<u32>;
@group(0) @binding(7) var<storage, read_write> force: array<vec4<f32>>;
@group(0) @binding(8) var<storage, read> fsw: array<FluidOut>;

@compute @workgroup_size(256)
fn main(@builtin(workgroup_id) wid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>,
        @builtin(local_invocation_id) lid: vec3<u32>) {
    let b = flat_id(wid, nwg, lid);
    if (b >= P.nb) { return; }
    let pb = pos_s[b];
    let sb = bsw[b];
    let m_f = P.vol_f * P.rho0;
    var fp_sum = vec3<f32>(0.0);
    var fv_sum = vec3<f32>(0.0);
    var g_sum = vec3<f32>(0.0);
    let e = row_start[b + 1u] - 1u;   // last entry is the diagonal
    for (var k = row_start[b]; k < e; k++) {
        let f = cols_at(k);
        if (f < P.nb) { continue; }
        let d = rij(pos_s[f], pb);
        let r2 = dot(d, d);
        if (r2 >= P.support2 || r2 < 1e-18) { continue; }
        let fp = kfp(sqrt(r2));
        if (sb.w > 0.0) {
            fp_sum += P.vol_f * P.vol_b * (press[f] + press[b]) * fp * d;
            g_sum += P.vol_f * P.vol_b * fp * d;
        }
        if (P.nu_b > 0.0) {
            let fo = fsw[f];
            let t = visc_tau_factor(fo.l1.z, fo.av.w != 0.0, fo.l1.w);
            let c = 2.0 * P.nu_b * P.vol_b * fp * r2 / (r2 + P.eta2) * t;
            fv_sum -= m_f * c * (vel[f].xyz - sb.xyz);
        }
    }
    let wet = sb.w > 0.0;
    force[3u * b] = vec4<f32>(fp_sum, select(0.0, press[b], wet));
    force[3u * b + 1u] = vec4<f32>(fv_sum, select(0.0, 1.0, wet));
    force[3u * b + 2u] = vec4<f32>(g_sum, 0.0);
}
