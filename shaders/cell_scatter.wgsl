// Neighbour grid, pass 2: scatter particle indices into their cell's slot range.
// `fill` starts as a copy of the scanned cell starts.
@group(0) @binding(1) var<storage, read> cell_of: array<u32>;
@group(0) @binding(2) var<storage, read_write> fill: array<atomic<u32>>;
@group(0) @binding(3) var<storage, read_write> sorted: array<u32>;

@compute @workgroup_size(256)
fn main(@builtin(workgroup_id) wid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>,
        @builtin(local_invocation_id) lid: vec3<u32>) {
    let i = flat_id(wid, nwg, lid);
    if (i >= P.n) { return; }
    let slot = atomicAdd(&fill[cell_of[i]], 1u);
    sorted[slot] = i;
}
