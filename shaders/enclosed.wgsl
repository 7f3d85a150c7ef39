// Census of the fluid for the enclosed-flow rule (isph::enclosed), after the fluid sweep:
// count[0] = free-surface fluid particles (D_i ≤ threshold, none once the flow is enclosed:
// CpuIsph::is_free_surface), and per fluid particle whether it may carry the pinned pressure
// (isph::enclosed::choose_pinned: a corrected, full support and no wall particle in its list).
@group(0) @binding(1) var<storage, read> fsw: array<FluidOut>;
@group(0) @binding(2) var<storage, read> row_start: array<u32>;
@group(0) @binding(3) var<storage, read> cols: chunked<u32>;
@group(0) @binding(4) var<storage, read_write> interior: array<u32>;
@group(0) @binding(5) var<storage, read_write> count: array<atomic<u32>>;


@compute @workgroup_size(256)
fn census(@builtin(workgroup_id) wid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>,
          @builtin(local_invocation_id) lid: vec3<u32>) {
    let i = flat_id(wid, nwg, lid);
    if (i >= P.n) { return; }
    if (i < P.nb) { interior[i] = 0u; return; }
    let fi = fsw[i];
    if (is_surface(fi)) { atomicAdd(&count[0], 1u); }
    var ok = corrected(fi);
    let e = row_start[i + 1u] - 1u;   // last entry is the diagonal
    for (var k = row_start[i]; k < e && ok; k++) {
        ok = cols_at(k) >= P.nb;
    }
    interior[i] = select(0u, 1u, ok);
}
