// Stage 3 (spec §4.8; CpuIsph::correct), for every fluid i at r*:
//   (∇p)_i = L_i Σ_j V_j (p_j − p_i) F′_ij r_ij, or at a truncated peak (P.peak on, not
//            enclosed, a support the surface cuts, p_i > max(0, p_j)) Σ_j V_j p_j F′_ij r_ij
//   u^{n+1} = u* − Δt (∇p/ρ0 − g),   r^{n+1} = rⁿ + Δt (uⁿ + u^{n+1})/2
// With the wall clamp (spec §4.8), u^{n+1} and the position update's mean velocity lose their
// component towards the nearest wall particle within dp (its static normal, its velocity).
// And the step statistics (atomics on f32 bit patterns: for x ≥ 0 the u32 order is the f32
// order, NaN sorts above +inf): max |u|², max |Δu|², free-surface and uncorrected counts, and
// in stats[5] the truncated peaks.
@group(0) @binding(1) var<storage, read> pos_s: array<Pos>;
@group(0) @binding(2) var<storage, read> ustar: array<vec4<f32>>;
@group(0) @binding(3) var<storage, read> fsw: array<FluidOut>;
@group(0) @binding(4) var<storage, read> press: array<f32>;
@group(0) @binding(5) var<storage, read> row_start: array<u32>;
@group(0) @binding(6) var<storage, read> cols: chunked<u32>;
@group(0) @binding(7) var<storage, read_write> pos: array<Pos>;
@group(0) @binding(8) var<storage, read_write> vel: array<vec4<f32>>;
@group(0) @binding(9) var<storage, read_write> stats: array<atomic<u32>>;
@group(0) @binding(10) var<storage, read> walls: array<Wall>;

var<workgroup> wmax: array<vec4<u32>, 256>;

fn bits(x: f32) -> u32 {
    if (x != x) { return 0x7fc00000u; }
    return bitcast<u32>(max(x, 0.0));
}

@compute @workgroup_size(256)
fn main(@builtin(workgroup_id) wid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>,
        @builtin(local_invocation_id) lid: vec3<u32>) {
    let i = flat_id(wid, nwg, lid);
    var st = vec4<u32>(0u);
    if (i >= P.nb && i < P.n) {
        let fi = fsw[i];
        let pi = pos_s[i];
        let p0 = press[i];
        var gp = vec3<f32>(0.0);
        // The truncated peak's sums, only where one is possible (CpuIsph::correct).
        let may_peak = P.peak != 0u && P.enclosed == 0u && truncated(fi) && p0 > 0.0;
        var g_air = vec3<f32>(0.0);
        var pmax = 0.0;
        var near2 = P.clamp2;
        var wall = 0xffffffffu;
        let e = row_start[i + 1u] - 1u;
        for (var k = row_start[i]; k < e; k++) {
            let j = cols_at(k);
            let d = rij(pi, pos_s[j]);
            let r2 = dot(d, d);
            if (j < P.nb) {
                // Nearest wall: ties go to the lower index (CpuIsph::correct does the same).
                if (r2 < near2 || (r2 == near2 && j < wall && r2 < P.clamp2)) {
                    near2 = r2;
                    wall = j;
                }
            }
            if (r2 >= P.support2 || r2 < 1e-18) { continue; }
            let c = vol(j) * kfp(sqrt(r2));
            gp += c * (press[j] - p0) * d;
            if (may_peak) {
                g_air += c * press[j] * d;
                pmax = max(pmax, press[j]);
            }
        }
        gp = vec3<f32>(fi.l0.x * gp.x + fi.l0.y * gp.y + fi.l0.z * gp.z,
                       fi.l0.y * gp.x + fi.l0.w * gp.y + fi.l1.x * gp.z,
                       fi.l0.z * gp.x + fi.l1.x * gp.y + fi.l1.y * gp.z);
        if (may_peak && p0 > pmax) {
            gp = g_air;
            atomicAdd(&stats[5], 1u);   // rare: one atomic per peak (stats[4] is finish.wgsl's)
        }
        let g = vec3<f32>(P.gx, P.gy, P.gz);
        var u = ustar[i].xyz - P.dt * (gp / P.rho0 - g);
        let un = vel[i].xyz;
        var avg = 0.5 * (un + u);
        if (wall != 0xffffffffu) {
            let wv = walls[wall].v.xyz;
            let wn = walls[wall].n.xyz;
            u = clamp_towards_wall(u, wv, wn);
            avg = clamp_towards_wall(0.5 * (un + u), wv, wn);
        }
        var q = pos[i];
        q.o = q.o + P.dt * avg;
        pos[i] = wrap(renorm(q));
        vel[i] = vec4<f32>(u, 0.0);
        let du = u - un;
        let surface = is_surface(fi);
        st = vec4<u32>(bits(dot(u, u)), bits(dot(du, du)),
                       select(0u, 1u, surface), select(1u, 0u, corrected(fi)));
    }
    wmax[lid.x] = st;
    workgroupBarrier();
    for (var off = 128u; off > 0u; off /= 2u) {
        if (lid.x < off) {
            let a = wmax[lid.x];
            let b = wmax[lid.x + off];
            wmax[lid.x] = vec4<u32>(max(a.x, b.x), max(a.y, b.y), a.z + b.z, a.w + b.w);
        }
        workgroupBarrier();
    }
    if (lid.x == 0u) {
        let s = wmax[0];
        atomicMax(&stats[0], s.x);
        atomicMax(&stats[1], s.y);
        atomicAdd(&stats[2], s.z);
        atomicAdd(&stats[3], s.w);
    }
}
