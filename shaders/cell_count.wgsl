// Neighbour grid, pass 1: the sort cell of every particle (its integer cell clamped to the
// grid) and the particle count per cell (counting sort, as sph::grid does on the CPU).
@group(0) @binding(1) var<storage, read> pos_s: array<Pos>;
@group(0) @binding(2) var<storage, read_write> cell_of: array<u32>;
@group(0) @binding(3) var<storage, read_write> count: array<atomic<u32>>;

fn sort_cell(c: vec3<i32>) -> u32 {
    let d = vec3<i32>(i32(P.dimx), i32(P.dimy), i32(P.dimz));
    let k = vec3<u32>(clamp(c, vec3<i32>(0), d - vec3<i32>(1)));
    return (k.z * P.dimy + k.y) * P.dimx + k.x;
}

@compute @workgroup_size(256)
fn main(@builtin(workgroup_id) wid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>,
        @builtin(local_invocation_id) lid: vec3<u32>) {
    let i = flat_id(wid, nwg, lid);
    if (i >= P.n) { return; }
    let c = sort_cell(pos_s[i].c);
    cell_of[i] = c;
    atomicAdd(&count[c], 1u);
}
