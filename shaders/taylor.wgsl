// C_s shifting's velocity correction (isph::lind_shifting::taylor_velocity; Lind et al. 2012 §3):
// the velocity is carried to the shifted position by a first-order Taylor expansion with the
// corrected gradient, at r^{n+1} (before the shift) with the r* list:
//   u_i ← u_i + Σ_j V_j (u_j − u_i) (δr_i · L_i ∇W_ij),   δr_i = shifted_i − r_i,
// walls with the velocity the fluid sees on them, dry walls (s_b = 0) skipped. Output: every
// particle's velocity in `out` (walls unchanged), copied over `vel` by the host.
@group(0) @binding(1) var<storage, read> pos: array<Pos>;
@group(0) @binding(2) var<storage, read> shifted: array<Pos>;
@group(0) @binding(3) var<storage, read> vel: array<vec4<f32>>;
@group(0) @binding(4) var<storage, read> fsw: array<FluidOut>;
@group(0) @binding(5) var<storage, read> bsw: array<vec4<f32>>;
@group(0) @binding(6) var<storage, read> row_start: array<u32>;
@group(0) @binding(7) var<storage, read> cols: chunked<u32>;
@group(0) @binding(8) var<storage, read_write> out: array<vec4<f32>>;


@compute @workgroup_size(256)
fn main(@builtin(workgroup_id) wid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>,
        @builtin(local_invocation_id) lid: vec3<u32>) {
    let i = flat_id(wid, nwg, lid);
    if (i >= P.n) { return; }
    if (i < P.nb) { out[i] = vel[i]; return; }
    let pi = pos[i];
    let d = rij(shifted[i], pi);
    let ui = vel[i].xyz;
    if (dot(d, d) == 0.0) { out[i] = vel[i]; return; }
    let fi = fsw[i];
    var du = vec3<f32>(0.0);
    let e = row_start[i + 1u] - 1u;   // last entry is the diagonal
    for (var k = row_start[i]; k < e; k++) {
        let j = cols_at(k);
        if (j < P.nb && bsw[j].w <= 0.0) { continue; }
        let r = rij(pi, pos[j]);
        let r2 = dot(r, r);
        if (r2 >= P.support2 || r2 < 1e-18) { continue; }
        let g = kfp(sqrt(r2)) * r;
        let gw = vec3<f32>(fi.l0.x * g.x + fi.l0.y * g.y + fi.l0.z * g.z,
                           fi.l0.y * g.x + fi.l0.w * g.y + fi.l1.x * g.z,
                           fi.l0.z * g.x + fi.l1.x * g.y + fi.l1.y * g.z);
        var uj = vel[j].xyz;
        if (j < P.nb) { uj = bsw[j].xyz; }
        du += vol(j) * dot(d, gw) * (uj - ui);
    }
    out[i] = vec4<f32>(ui + du, 0.0);
}
