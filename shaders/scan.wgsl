// Exclusive prefix sum in place over `len` u32 (one workgroup: each of 256 invocations scans a
// contiguous chunk serially, the chunk totals are scanned in shared memory). data[len] receives
// the total. `add` is added to every element before the scan (1 turns neighbour counts into
// PPE row lengths: neighbours + the diagonal).
struct ScanArgs { len: u32, add: u32, _a: u32, _b: u32 };
@group(0) @binding(1) var<uniform> S: ScanArgs;
@group(0) @binding(2) var<storage, read_write> data: array<u32>;

var<workgroup> part: array<u32, 256>;

@compute @workgroup_size(256)
fn main(@builtin(local_invocation_id) lid: vec3<u32>) {
    let t = lid.x;
    let chunk = (S.len + 255u) / 256u;
    let a = min(t * chunk, S.len);
    let b = min(a + chunk, S.len);
    var s = 0u;
    for (var k = a; k < b; k++) { s += data[k] + S.add; }
    part[t] = s;
    workgroupBarrier();
    // Hillis–Steele inclusive scan of the 256 chunk totals.
    for (var off = 1u; off < 256u; off *= 2u) {
        var v = 0u;
        if (t >= off) { v = part[t - off]; }
        workgroupBarrier();
        part[t] += v;
        workgroupBarrier();
    }
    var run = part[t] - s;
    for (var k = a; k < b; k++) {
        let v = data[k] + S.add;
        data[k] = run;
        run += v;
    }
    if (t == 255u) { data[S.len] = part[255]; }
}
