// Predictor (spec §4.4): u* = uⁿ + Δt a_visc for the fluid; walls carry the velocity the PPE
// source sees: the mirrored one of the boundary sweep, or their own with P.wall_src
// (CpuIsph::predict). Gravity enters in the corrector.
@group(0) @binding(1) var<storage, read> vel: array<vec4<f32>>;
@group(0) @binding(2) var<storage, read> bsw: array<vec4<f32>>;
@group(0) @binding(3) var<storage, read> fsw: array<FluidOut>;
@group(0) @binding(4) var<storage, read_write> ustar: array<vec4<f32>>;
@group(0) @binding(5) var<storage, read> walls: array<Wall>;

@compute @workgroup_size(256)
fn main(@builtin(workgroup_id) wid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>,
        @builtin(local_invocation_id) lid: vec3<u32>) {
    let i = flat_id(wid, nwg, lid);
    if (i >= P.n) { return; }
    if (i < P.nb) {
        ustar[i] = vec4<f32>(select(bsw[i].xyz, walls[i].v.xyz, P.wall_src != 0u), 0.0);
    } else {
        ustar[i] = vec4<f32>(vel[i].xyz + P.dt * fsw[i].av.xyz, 0.0);
    }
}
