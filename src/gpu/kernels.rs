//! Shader modules, pipelines and the dispatch / upload / read-back plumbing.
//!
//! Each stage is one WGSL file in `shaders/`, prefixed with `shaders/common.wgsl`. The bind
//! group layout of a module is read off its `@binding` declarations (uniform, storage read or
//! read_write), so every entry point of a module shares one layout and the host always binds
//! the module's full binding list in order — no per-entry-point bookkeeping.
//!
//! Arrays that grow with the PPE's stored entries (its columns and values) can exceed the
//! adapter's storage binding limit on big 3-D cases, so they are [`Chunked`]: a shader declares
//! them as `var<storage, …> NAME: chunked<T>;` and [`Module`] expands that into K bindings
//! `NAME_0 … NAME_{K−1}` of 2^`CHUNK_SHIFT` elements each and the accessors `NAME_at(k)` (and
//! `NAME_set(k, v)` where writable) that pick the chunk by `k >> CHUNK_SHIFT`; with K = 1 the
//! accessor is a plain index. The host binds a [`Chunked`] where the shader declared the array
//! ([`Bindable`]), and [`bind_group`] spreads its chunks over the K bindings.

use std::borrow::Cow;

use super::device::{GpuDevice, GpuError};

pub const WG: u32 = 256;
/// Workgroups of the reduction kernels (grid-stride); their partials are summed in one group.
pub const NPART: u32 = 256;

const COMMON: &str = include_str!("../../shaders/common.wgsl");

/// Constants the CPU stages define, written into every module so that the two backends
/// cannot drift apart (a shader literal would).
fn host_constants() -> String {
    use crate::isph::free_surface::SCAN_LAMBDA;
    use crate::isph::step::{VISC_TAU_MAX, VISC_TAU_MIN};
    format!(
        "const VISC_TAU_MIN: f32 = {VISC_TAU_MIN:?};\nconst VISC_TAU_MAX: f32 = {VISC_TAU_MAX:?};\n\
         const SCAN_LAMBDA: f32 = {SCAN_LAMBDA:?};\n"
    )
}

/// Most chunks one array may be split into: bindings of chunk c ≥ 1 of the array declared at
/// binding b are numbered `CHUNK_BINDING0 + b·MAX_CHUNKS + c`, which stays below wgpu's
/// default `max_bindings_per_bind_group` (1000) for b < 29.
pub const MAX_CHUNKS: u32 = 32;
const CHUNK_BINDING0: u32 = 32;

fn chunk_binding(base: u32, c: u32) -> u32 {
    if c == 0 {
        base
    } else {
        CHUNK_BINDING0 + base * MAX_CHUNKS + c
    }
}

/// One `@binding(b) var<storage, ACCESS> NAME: chunked<T>;` line, parsed.
struct ChunkedDecl<'a> {
    base: u32,
    access: &'a str,
    name: &'a str,
    ty: &'a str,
}

fn parse_chunked(line: &str) -> Option<ChunkedDecl<'_>> {
    let (head, tail) = line.split_once(": chunked<")?;
    let ty = tail.split('>').next()?.trim();
    let base = line
        .split("@binding(")
        .nth(1)?
        .split(')')
        .next()?
        .parse()
        .ok()?;
    let access = if head.contains("read_write") {
        "read_write"
    } else {
        "read"
    };
    let name = head.rsplit(' ').next()?.trim();
    Some(ChunkedDecl {
        base,
        access,
        name,
        ty,
    })
}

/// `src` with every `chunked<T>` declaration replaced by its `chunks` bindings and accessors.
fn expand_chunked(src: &str, chunks: u32) -> String {
    let mut out = String::with_capacity(src.len());
    for line in src.lines() {
        let Some(d) = parse_chunked(line) else {
            out.push_str(line);
            out.push('\n');
            continue;
        };
        let ChunkedDecl {
            base,
            access,
            name,
            ty,
        } = d;
        assert!(
            base < 29 && matches!(ty, "u32" | "f32" | "i32"),
            "chunked array {name}: binding {base} < 29 and a 4-byte element type"
        );
        for c in 0..chunks {
            let b = chunk_binding(base, c);
            out.push_str(&format!(
                "@group(0) @binding({b}) var<storage, {access}> {name}_{c}: array<{ty}>;\n"
            ));
        }
        let writable = access == "read_write";
        if chunks == 1 {
            out.push_str(&format!(
                "fn {name}_at(k: u32) -> {ty} {{ return {name}_0[k]; }}\n"
            ));
            if writable {
                out.push_str(&format!(
                    "fn {name}_set(k: u32, v: {ty}) {{ {name}_0[k] = v; }}\n"
                ));
            }
            continue;
        }
        let case = |c: u32, body: &str| {
            if c + 1 == chunks {
                format!("        default: {{ {body} }}\n")
            } else {
                format!("        case {c}u: {{ {body} }}\n")
            }
        };
        out.push_str(&format!(
            "fn {name}_at(k: u32) -> {ty} {{\n    let o = k & CHUNK_MASK;\n    var r: {ty};\n    \
             switch (k >> CHUNK_SHIFT) {{\n"
        ));
        for c in 0..chunks {
            out.push_str(&case(c, &format!("r = {name}_{c}[o];")));
        }
        out.push_str("    }\n    return r;\n}\n");
        if writable {
            out.push_str(&format!(
                "fn {name}_set(k: u32, v: {ty}) {{\n    let o = k & CHUNK_MASK;\n    \
                 switch (k >> CHUNK_SHIFT) {{\n"
            ));
            for c in 0..chunks {
                out.push_str(&case(c, &format!("{name}_{c}[o] = v;")));
            }
            out.push_str("    }\n}\n");
        }
    }
    out
}

/// Storage bindings of `src` (with `common.wgsl`) that are not chunked, and its chunked arrays.
fn binding_counts(src: &str) -> (u32, u32) {
    let (mut plain, mut arrays) = (0, 0);
    for line in COMMON.lines().chain(src.lines()) {
        if !line.contains("@binding(") || !line.contains("var<storage") {
            continue;
        }
        if parse_chunked(line).is_some() {
            arrays += 1;
        } else {
            plain += 1;
        }
    }
    (plain, arrays)
}

/// Most chunks per array that every module of `sources` can bind within the adapter's
/// `max_storage_buffers_per_shader_stage`: a module with p plain storage bindings and a
/// chunked arrays needs p + a·K ≤ the limit. At least 1 (the unsplit layout, whatever the
/// limit), at most [`MAX_CHUNKS`].
pub fn max_chunks(dev: &GpuDevice, sources: &[&str]) -> u32 {
    let limit = dev.report.max_storage_per_stage;
    sources
        .iter()
        .map(|s| binding_counts(s))
        .filter(|&(_, a)| a > 0)
        .map(|(p, a)| limit.saturating_sub(p) / a)
        .fold(MAX_CHUNKS, u32::min)
        .max(1)
}

/// A compiled module: its bind group layout and the pipelines of its entry points.
pub struct Module {
    pub layout: wgpu::BindGroupLayout,
    /// Bindings the host passes (a chunked array counts once).
    pub nbind: usize,
    /// Chunks per chunked array, and the bindings they were declared at.
    pub chunks: u32,
    chunked: Vec<u32>,
    pipelines: Vec<(&'static str, wgpu::ComputePipeline)>,
}

impl Module {
    /// A module without chunked arrays, or with every chunked array in one binding.
    pub fn new(dev: &GpuDevice, name: &str, src: &str, entries: &[&'static str]) -> Module {
        Self::chunked(dev, name, src, entries, 1)
    }

    /// A module whose `chunked<T>` arrays are split into `chunks` bindings each.
    pub fn chunked(
        dev: &GpuDevice,
        name: &str,
        src: &str,
        entries: &[&'static str],
        chunks: u32,
    ) -> Module {
        let chunks = chunks.clamp(1, MAX_CHUNKS);
        let chunked: Vec<u32> = src
            .lines()
            .filter_map(parse_chunked)
            .map(|d| d.base)
            .collect();
        let shift = dev.chunk_shift();
        let consts = format!(
            "const CHUNK_SHIFT: u32 = {shift}u;\nconst CHUNK_MASK: u32 = {}u;\n",
            ((1u64 << shift) - 1) as u32
        );
        let text = format!(
            "{}{consts}{COMMON}\n{}",
            host_constants(),
            expand_chunked(src, chunks)
        );
        let device = &dev.device;
        let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some(name),
            source: wgpu::ShaderSource::Wgsl(Cow::Owned(text.clone())),
        });
        let mut binds: Vec<(u32, wgpu::BufferBindingType)> = Vec::new();
        for line in text.lines() {
            let Some(at) = line.find("@binding(") else {
                continue;
            };
            let rest = &line[at + 9..];
            let Some(num) = rest.split(')').next().and_then(|s| s.parse::<u32>().ok()) else {
                continue;
            };
            let ty = if line.contains("var<uniform>") {
                wgpu::BufferBindingType::Uniform
            } else {
                wgpu::BufferBindingType::Storage {
                    read_only: !line.contains("read_write"),
                }
            };
            binds.push((num, ty));
        }
        binds.sort_by_key(|b| b.0);
        let layout_entries: Vec<wgpu::BindGroupLayoutEntry> = binds
            .iter()
            .map(|&(binding, ty)| wgpu::BindGroupLayoutEntry {
                binding,
                visibility: wgpu::ShaderStages::COMPUTE,
                ty: wgpu::BindingType::Buffer {
                    ty,
                    has_dynamic_offset: false,
                    min_binding_size: None,
                },
                count: None,
            })
            .collect();
        let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some(name),
            entries: &layout_entries,
        });
        let pl = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some(name),
            bind_group_layouts: &[Some(&layout)],
            immediate_size: 0,
        });
        let pipelines = entries
            .iter()
            .map(|&e| {
                let p = device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
                    label: Some(e),
                    layout: Some(&pl),
                    module: &module,
                    entry_point: Some(e),
                    compilation_options: Default::default(),
                    cache: None,
                });
                (e, p)
            })
            .collect();
        Module {
            layout,
            nbind: binds.iter().filter(|b| b.0 < CHUNK_BINDING0).count(),
            chunks,
            chunked,
            pipelines,
        }
    }

    fn pipeline(&self, entry: &str) -> &wgpu::ComputePipeline {
        &self
            .pipelines
            .iter()
            .find(|p| p.0 == entry)
            .expect("entry point registered with the module")
            .1
    }
}

/// Workgroup counts for `items` invocations, split over y above 65535 groups.
pub fn groups(items: u32) -> (u32, u32) {
    let g = items.div_ceil(WG).max(1);
    if g <= 65535 {
        (g, 1)
    } else {
        (65535, g.div_ceil(65535))
    }
}

/// What a binding takes: one buffer, or the chunks of a [`Chunked`] array.
pub trait Bindable {
    fn parts(&self) -> &[wgpu::Buffer];
}

impl Bindable for wgpu::Buffer {
    fn parts(&self) -> &[wgpu::Buffer] {
        std::slice::from_ref(self)
    }
}

/// The bind group of `bufs` bound to bindings 0, 1, 2, … of module `m`. A chunked binding
/// takes a [`Chunked`] of at most `m.chunks` chunks; missing chunks repeat its last one (never
/// indexed: the array's indices stay below its length).
pub fn bind_group(dev: &GpuDevice, m: &Module, bufs: &[&dyn Bindable]) -> wgpu::BindGroup {
    assert_eq!(bufs.len(), m.nbind, "binding count");
    let mut entries: Vec<wgpu::BindGroupEntry> = Vec::with_capacity(bufs.len());
    for (k, b) in bufs.iter().enumerate() {
        let k = k as u32;
        let parts = b.parts();
        if m.chunked.contains(&k) {
            assert!(
                !parts.is_empty() && parts.len() as u32 <= m.chunks,
                "binding {k}: {} chunks for a module compiled for {}",
                parts.len(),
                m.chunks
            );
            for c in 0..m.chunks {
                let part = &parts[(c as usize).min(parts.len() - 1)];
                entries.push(wgpu::BindGroupEntry {
                    binding: chunk_binding(k, c),
                    resource: part.as_entire_binding(),
                });
            }
        } else {
            assert_eq!(parts.len(), 1, "binding {k} takes one buffer");
            entries.push(wgpu::BindGroupEntry {
                binding: k,
                resource: parts[0].as_entire_binding(),
            });
        }
    }
    dev.device.create_bind_group(&wgpu::BindGroupDescriptor {
        label: None,
        layout: &m.layout,
        entries: &entries,
    })
}

/// Records one dispatch of `entry` into an open compute pass (wgpu orders dispatches of a
/// pass and inserts the storage barriers between them).
pub fn record(
    pass: &mut wgpu::ComputePass<'_>,
    m: &Module,
    entry: &str,
    bg: &wgpu::BindGroup,
    grid: (u32, u32),
) {
    pass.set_pipeline(m.pipeline(entry));
    pass.set_bind_group(0, bg, &[]);
    pass.dispatch_workgroups(grid.0, grid.1, 1);
}

/// Encodes one dispatch of `entry` with `bufs` bound to bindings 0, 1, 2, … .
pub fn dispatch(
    dev: &GpuDevice,
    enc: &mut wgpu::CommandEncoder,
    m: &Module,
    entry: &str,
    bufs: &[&dyn Bindable],
    grid: (u32, u32),
) {
    let bg = bind_group(dev, m, bufs);
    let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor {
        label: Some(entry),
        timestamp_writes: None,
    });
    record(&mut pass, m, entry, &bg, grid);
}

/// A storage buffer of `bytes` (at least 16), checked against the binding limit.
pub fn storage(dev: &GpuDevice, name: &'static str, bytes: u64) -> Result<wgpu::Buffer, GpuError> {
    let bytes = bytes.max(16).next_multiple_of(16);
    if bytes > dev.max_binding() {
        return Err(GpuError::TooLarge {
            name,
            bytes,
            limit: dev.max_binding(),
        });
    }
    Ok(dev.device.create_buffer(&wgpu::BufferDescriptor {
        label: Some(name),
        size: bytes,
        usage: wgpu::BufferUsages::STORAGE
            | wgpu::BufferUsages::COPY_SRC
            | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    }))
}

/// An array of 4-byte elements stored in as many buffers ("chunks") of 2^`dev.chunk_shift()`
/// elements as its length needs (the last one shorter), so that each fits the adapter's
/// storage binding limit. The shaders address it through `NAME_at(k)` (see the module docs).
pub struct Chunked {
    bufs: Vec<wgpu::Buffer>,
    shift: u32,
    len: usize,
}

impl Bindable for Chunked {
    fn parts(&self) -> &[wgpu::Buffer] {
        &self.bufs
    }
}

impl Chunked {
    /// Room for `len` elements (at least one chunk). More than `max_chunks` chunks (what
    /// the shaders can bind, [`max_chunks`]) is refused, naming the array, its size and
    /// the limits.
    pub fn new(
        dev: &GpuDevice,
        name: &'static str,
        len: usize,
        max_chunks: u32,
    ) -> Result<Chunked, GpuError> {
        let shift = dev.chunk_shift();
        let per = 1usize << shift;
        let chunks = len.div_ceil(per).max(1);
        // The shaders index with u32: never more chunks than 2^32 elements fill.
        let max_chunks = max_chunks.min(((1u64 << 32) >> shift) as u32);
        if chunks > max_chunks as usize {
            return Err(GpuError::TooManyChunks {
                name,
                bytes: len as u64 * 4,
                chunk_bytes: per as u64 * 4,
                chunks,
                max_chunks,
                per_stage: dev.report.max_storage_per_stage,
            });
        }
        let bufs = (0..chunks)
            .map(|c| storage(dev, name, (len - c * per).min(per) as u64 * 4))
            .collect::<Result<_, _>>()?;
        Ok(Chunked { bufs, shift, len })
    }

    /// Elements it holds.
    pub fn len(&self) -> usize {
        self.len
    }

    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    pub fn chunks(&self) -> u32 {
        self.bufs.len() as u32
    }

    /// Element range of chunk `c` within the first `count` elements.
    fn span(&self, c: usize, count: usize) -> std::ops::Range<usize> {
        let per = 1usize << self.shift;
        (c * per).min(count)..((c + 1) * per).min(count)
    }

    /// Writes `data` (4-byte elements, at most `len`) from element 0 on.
    pub fn write<T: bytemuck::Pod>(&self, dev: &GpuDevice, data: &[T]) {
        assert!(std::mem::size_of::<T>() == 4 && data.len() <= self.len);
        for (c, b) in self.bufs.iter().enumerate() {
            write(dev, b, &data[self.span(c, data.len())]);
        }
    }

    /// Writes `data` over the elements from `first` on, across chunk boundaries.
    pub fn write_at<T: bytemuck::Pod>(&self, dev: &GpuDevice, first: usize, data: &[T]) {
        assert!(std::mem::size_of::<T>() == 4 && first + data.len() <= self.len);
        let per = 1usize << self.shift;
        let end = first + data.len();
        for (c, b) in self.bufs.iter().enumerate() {
            let (lo, hi) = ((c * per).max(first), ((c + 1) * per).min(end));
            if lo < hi {
                let bytes = bytemuck::cast_slice(&data[lo - first..hi - first]);
                dev.queue
                    .write_buffer(b, ((lo - c * per) * 4) as u64, bytes);
            }
        }
    }

    /// Elements `first .. first + count`, across chunk boundaries.
    pub fn read_range<T: bytemuck::Pod>(
        &self,
        dev: &GpuDevice,
        first: usize,
        count: usize,
    ) -> Result<Vec<T>, GpuError> {
        assert!(std::mem::size_of::<T>() == 4 && first + count <= self.len);
        let per = 1usize << self.shift;
        let end = first + count;
        let mut out = Vec::with_capacity(count);
        for (c, b) in self.bufs.iter().enumerate() {
            let (lo, hi) = ((c * per).max(first), ((c + 1) * per).min(end));
            if lo < hi {
                out.extend(read_at::<T>(dev, b, lo - c * per, hi - lo)?);
            }
        }
        Ok(out)
    }

    /// The first `count` elements.
    pub fn read<T: bytemuck::Pod>(
        &self,
        dev: &GpuDevice,
        count: usize,
    ) -> Result<Vec<T>, GpuError> {
        assert!(std::mem::size_of::<T>() == 4 && count <= self.len);
        let mut out = Vec::with_capacity(count);
        for (c, b) in self.bufs.iter().enumerate() {
            let r = self.span(c, count);
            out.extend(read::<T>(dev, b, r.len())?);
        }
        Ok(out)
    }
}

pub fn uniform(dev: &GpuDevice, name: &'static str, bytes: u64) -> wgpu::Buffer {
    dev.device.create_buffer(&wgpu::BufferDescriptor {
        label: Some(name),
        size: bytes.next_multiple_of(16),
        usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    })
}

/// Copies `count` elements of `buf` back to the host (waits for all submitted work).
pub fn read<T: bytemuck::Pod>(
    dev: &GpuDevice,
    buf: &wgpu::Buffer,
    count: usize,
) -> Result<Vec<T>, GpuError> {
    read_at(dev, buf, 0, count)
}

/// Like [`read`], from element `first` on.
pub fn read_at<T: bytemuck::Pod>(
    dev: &GpuDevice,
    buf: &wgpu::Buffer,
    first: usize,
    count: usize,
) -> Result<Vec<T>, GpuError> {
    let offset = (first * std::mem::size_of::<T>()) as u64;
    let bytes = (count * std::mem::size_of::<T>()) as u64;
    if bytes == 0 {
        return Ok(Vec::new());
    }
    let padded = bytes.next_multiple_of(4);
    let staging = dev.device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("readback"),
        size: padded,
        usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    });
    let mut enc = dev.device.create_command_encoder(&Default::default());
    enc.copy_buffer_to_buffer(buf, offset, &staging, 0, padded);
    dev.queue.submit([enc.finish()]);
    let (tx, rx) = std::sync::mpsc::channel();
    staging.slice(..).map_async(wgpu::MapMode::Read, move |r| {
        let _ = tx.send(r);
    });
    dev.device
        .poll(wgpu::PollType::wait_indefinitely())
        .map_err(|e| GpuError::Readback(e.to_string()))?;
    rx.recv()
        .map_err(|e| GpuError::Readback(e.to_string()))?
        .map_err(|e| GpuError::Readback(e.to_string()))?;
    let out = {
        let view = staging
            .slice(..)
            .get_mapped_range()
            .map_err(|e| GpuError::Readback(e.to_string()))?;
        bytemuck::pod_collect_to_vec::<u8, T>(&view[..bytes as usize])
    };
    staging.unmap();
    Ok(out)
}

pub fn write<T: bytemuck::Pod>(dev: &GpuDevice, buf: &wgpu::Buffer, data: &[T]) {
    if !data.is_empty() {
        dev.queue.write_buffer(buf, 0, bytemuck::cast_slice(data));
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const DECL: &str = "@group(0) @binding(7) var<storage, read_write> vals: chunked<f32>;";

    /// One chunk: a single binding at the declared slot and accessors that index it directly
    /// (no shift, no branch), i.e. the unsplit shader.
    #[test]
    fn one_chunk_is_a_plain_index() {
        let s = expand_chunked(DECL, 1);
        assert_eq!(
            s,
            "@group(0) @binding(7) var<storage, read_write> vals_0: array<f32>;\n\
             fn vals_at(k: u32) -> f32 { return vals_0[k]; }\n\
             fn vals_set(k: u32, v: f32) { vals_0[k] = v; }\n"
        );
    }

    /// K chunks: chunk 0 at the declared slot, the others above every plain binding, and a
    /// switch on `k >> CHUNK_SHIFT` in both accessors; the plain/chunked counts the split rule
    /// uses.
    #[test]
    fn k_chunks_get_k_bindings_and_a_switch() {
        let s = expand_chunked(DECL, 3);
        for (c, b) in [(0, 7), (1, 32 + 7 * 32 + 1), (2, 32 + 7 * 32 + 2)] {
            let line = format!("@binding({b}) var<storage, read_write> vals_{c}: array<f32>;");
            assert!(s.contains(&line), "{line} missing in\n{s}");
        }
        assert_eq!(s.matches("switch (k >> CHUNK_SHIFT)").count(), 2, "{s}");
        assert!(
            s.contains("case 1u: { r = vals_1[o]; }") && s.contains("default: { vals_2[o] = v; }")
        );
        let src = format!("{DECL}\n@group(0) @binding(8) var<storage, read> x: array<f32>;");
        // common.wgsl declares only the uniform, so: one plain storage binding, one array.
        assert_eq!(binding_counts(&src), (1, 1));
    }
}
