// Neighbour grid, pass 3: insertion sort of each cell's indices, so the order inside a cell is
// ascending index, as the CPU's stable counting sort gives — the atomic scatter is not
// deterministic, and sums over neighbours must not depend on scheduling.
@group(0) @binding(1) var<storage, read> cell_start: array<u32>;
@group(0) @binding(2) var<storage, read_write> sorted: array<u32>;

@compute @workgroup_size(256)
fn main(@builtin(workgroup_id) wid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>,
        @builtin(local_invocation_id) lid: vec3<u32>) {
    let c = flat_id(wid, nwg, lid);
    if (c >= P.ncells) { return; }
    let a = cell_start[c];
    let b = cell_start[c + 1u];
    for (var k = a + 1u; k < b; k++) {
        let v = sorted[k];
        var m = k;
        while (m > a && sorted[m - 1u] > v) {
            sorted[m] = sorted[m - 1u];
            m -= 1u;
        }
        sorted[m] = v;
    }
}
