// Stage 1b (Adami et al. 2012; isph::adami_boundary): for every wall particle b
//   s_b = Σ_f V_f W_bf,   ū_b = Σ_f V_f W_bf u_f / s_b,
// and the velocity the fluid sees: wall velocity (slip 0), 2 v_w − ū (no-slip, 1), ū (2).
// Output: (u_seen.xyz, s_b).
@group(0) @binding(1) var<storage, read> pos_s: array<Pos>;
@group(0) @binding(2) var<storage, read> vel: array<vec4<f32>>;
@group(0) @binding(3) var<storage, read> wall_vel: array<vec4<f32>>;
@group(0) @binding(4) var<storage, read> row_start: array<u32>;
@group(0) @binding(5) var<storage, read> cols: array<u32>;
@group(0) @binding(6) var<storage, read_write> bsw: array<vec4<f32>>;

@compute @workgroup_size(256)
fn main(@builtin(workgroup_id) wid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>,
        @builtin(local_invocation_id) lid: vec3<u32>) {
    let b = flat_id(wid, nwg, lid);
    if (b >= P.nb) { return; }
    let pb = pos_s[b];
    var s = 0.0;
    var u = vec3<f32>(0.0);
    let e = row_start[b + 1u] - 1u;   // last entry is the diagonal
    for (var k = row_start[b]; k < e; k++) {
        let j = cols[k];
        if (j < P.nb) { continue; }
        let d = rij(pb, pos_s[j]);
        let r2 = dot(d, d);
        if (r2 >= P.support2) { continue; }
        let w = P.vol_f * kw(sqrt(r2));
        s += w;
        u += w * vel[j].xyz;
    }
    let vw = wall_vel[b].xyz;
    var seen = vw;
    if (s > 0.0) {
        let ubar = u / s;
        if (P.slip == 1u) { seen = 2.0 * vw - ubar; }
        if (P.slip == 2u) { seen = ubar; }
    }
    bsw[b] = vec4<f32>(seen, s);
}
