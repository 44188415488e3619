//! The one compute pipeline / dispatch helper: bind-group layouts from the Rust binding
//! declarations, pipeline creation under an error scope, bind groups by binding name, and a
//! dispatch that reports its duration. Used by the conformance kernel and the path tracer.
//!
//! Bindings are declared once in Rust ([`BindingDecl`] slices beside the code that fills them:
//! `SCENE_BINDINGS` in `pathtrace::gpu_scene`, the path tracer's and the conformance kernel's
//! own); the test `bindings_match_naga_reflection` checks every declaration against the
//! composed shader's global variables as naga reflects them (name, group, binding, address
//! space), so no binding is matched by position anywhere.

use crate::buffer::{PassTimer, TimingSource, wait};
use crate::device::GpuContext;
use crate::error::GpuError;
use crate::shader::ComposedShader;
use std::time::{Duration, Instant};

/// What a binding holds.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BindingKind {
    /// `var<uniform>`.
    Uniform,
    /// `var<storage, read>` (`read_only`) or `var<storage, read_write>`.
    Storage { read_only: bool },
}

/// One binding of a shader, by the name of its WGSL variable.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct BindingDecl {
    pub name: &'static str,
    pub group: u32,
    pub binding: u32,
    pub kind: BindingKind,
}

impl BindingDecl {
    /// A uniform buffer.
    pub const fn uniform(name: &'static str, group: u32, binding: u32) -> Self {
        Self {
            name,
            group,
            binding,
            kind: BindingKind::Uniform,
        }
    }

    /// A read-only storage buffer.
    pub const fn storage(name: &'static str, group: u32, binding: u32) -> Self {
        Self {
            name,
            group,
            binding,
            kind: BindingKind::Storage { read_only: true },
        }
    }

    /// A read-write storage buffer.
    pub const fn storage_rw(name: &'static str, group: u32, binding: u32) -> Self {
        Self {
            name,
            group,
            binding,
            kind: BindingKind::Storage { read_only: false },
        }
    }

    fn layout_entry(&self) -> wgpu::BindGroupLayoutEntry {
        self.layout_entry_for(wgpu::ShaderStages::COMPUTE)
    }

    /// The layout entry of this buffer binding, visible to `visibility` (render pipelines
    /// declare their bindings from the same decls, e.g. the raster's texture group).
    pub(crate) fn layout_entry_for(
        &self,
        visibility: wgpu::ShaderStages,
    ) -> wgpu::BindGroupLayoutEntry {
        let ty = match self.kind {
            BindingKind::Uniform => wgpu::BufferBindingType::Uniform,
            BindingKind::Storage { read_only } => wgpu::BufferBindingType::Storage { read_only },
        };
        wgpu::BindGroupLayoutEntry {
            binding: self.binding,
            visibility,
            ty: wgpu::BindingType::Buffer {
                ty,
                has_dynamic_offset: false,
                min_binding_size: None,
            },
            count: None,
        }
    }
}

/// Pops an error scope into a [`GpuError::Wgpu`].
pub fn pop_scope(guard: wgpu::ErrorScopeGuard, operation: &'static str) -> Result<(), GpuError> {
    match pollster::block_on(guard.pop()) {
        Some(e) => Err(GpuError::Wgpu {
            operation,
            message: e.to_string(),
        }),
        None => Ok(()),
    }
}

/// The runtime checks of every compute module: wgpu's defaults (bounds checks where the driver
/// lacks its own) but without naga's forced loop bounding, a counter naga adds to every loop
/// so that a loop cannot run forever. On lavapipe that counter and its test run on every
/// iteration of the traversal loop: without it the Cornell box's kernel executes 6.1 % fewer
/// instructions (`bench/kernel_ir.sh`, docs/PERFORMANCE-render.md, session 12), with
/// bit-identical images. The price is a proof obligation, met by each loop of the compute
/// shaders:
/// - `trace` (`scene/bvh.wgsl`) visits each node of a tree at most once per ray: every child
///   reference follows its parent (`bvh_pack` refuses a BVH where one does not), so no
///   reference leads back, and the stack holds at most the depth the host allows;
/// - leaf, Sobol, microfacet, energy-table, conformance and queue loops run over constant or
///   record-given counts (at most 8 triangles per leaf; fixed bit and iteration counts);
/// - the binary searches (`find_interval`, `emitter_pmf`) shrink their interval every
///   iteration, whatever the comparisons give (NaN included);
/// - the megakernel's path loop ends each sample within 2 · max_depth + 2 iterations (a path
///   traces at most max_depth segments, each followed by at most one shadow ray), and stops
///   after `samples` samples.
pub const SHADER_CHECKS: wgpu::ShaderRuntimeChecks = wgpu::ShaderRuntimeChecks {
    force_loop_bounding: false,
    ..wgpu::ShaderRuntimeChecks::checked()
};

/// One pipeline of [`ComputeKernel::with_entries`]: (entry point, bind groups 0..n it binds,
/// its override constants).
pub type KernelEntry<'a> = (&'a str, usize, &'a [(&'a str, f64)]);

/// A compiled compute pipeline with its bind-group layouts (or several entry points of one
/// shader sharing them: [`Self::with_entries`]).
pub struct ComputeKernel {
    label: &'static str,
    /// One pipeline per entry point, in the order given; [`Self::dispatch`] runs the first.
    pipelines: Vec<wgpu::ComputePipeline>,
    /// The bind groups each pipeline binds (0..n).
    group_counts: Vec<usize>,
    /// One layout per group, groups 0, 1, … in order.
    layouts: Vec<wgpu::BindGroupLayout>,
    bindings: Vec<BindingDecl>,
}

impl ComputeKernel {
    /// Compiles `entry` of `shader` with the override `constants`; `groups[g]` declares the
    /// bindings of group g.
    pub fn new(
        ctx: &GpuContext,
        label: &'static str,
        shader: &ComposedShader,
        entry: &str,
        groups: &[&[BindingDecl]],
        constants: &[(&str, f64)],
    ) -> Result<Self, GpuError> {
        Self::with_entries(
            ctx,
            label,
            shader,
            &[(entry, groups.len(), constants)],
            groups,
        )
    }

    /// [`Self::new`] for several entry points of `shader`, one pipeline each, sharing the
    /// module, the bind-group layouts and so the bind groups ([`Self::encode`] picks one).
    /// Entry (name, n, constants) binds groups 0..n and is compiled with its override
    /// constants (one entry point can be several pipelines). A dispatch's usage scope holds only
    /// its pipeline's groups, so a buffer one entry writes in group n can be another's indirect
    /// arguments.
    pub fn with_entries(
        ctx: &GpuContext,
        label: &'static str,
        shader: &ComposedShader,
        entries: &[KernelEntry<'_>],
        groups: &[&[BindingDecl]],
    ) -> Result<Self, GpuError> {
        let guard = ctx.device.push_error_scope(wgpu::ErrorFilter::Validation);
        let desc = wgpu::ShaderModuleDescriptor {
            label: Some(label),
            source: wgpu::ShaderSource::Wgsl(shader.text.into()),
        };
        // SAFETY: the one obligation of a module without loop bounding is that no loop of the
        // shader runs forever (see `SHADER_CHECKS`), which every compute shader of this crate
        // meets by construction.
        #[expect(
            unsafe_code,
            reason = "naga's forced loop bounds cost 6 % of the path tracer's kernel instructions on lavapipe; every loop here is bounded by construction"
        )]
        let module = unsafe { ctx.device.create_shader_module_trusted(desc, SHADER_CHECKS) };
        let layouts: Vec<wgpu::BindGroupLayout> = groups
            .iter()
            .map(|decls| {
                let entries: Vec<_> = decls.iter().map(BindingDecl::layout_entry).collect();
                ctx.device
                    .create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
                        label: Some(label),
                        entries: &entries,
                    })
            })
            .collect();
        let layout_refs: Vec<Option<&wgpu::BindGroupLayout>> = layouts.iter().map(Some).collect();
        let pipeline_layouts: Vec<wgpu::PipelineLayout> = (0..=layouts.len())
            .map(|n| {
                ctx.device
                    .create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
                        label: Some(label),
                        bind_group_layouts: &layout_refs[..n],
                        immediate_size: 0,
                    })
            })
            .collect();
        let pipelines = entries
            .iter()
            .map(|&(entry, n, constants)| {
                let pipeline_layout = &pipeline_layouts[n.min(layouts.len())];
                ctx.device
                    .create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
                        label: Some(label),
                        layout: Some(pipeline_layout),
                        module: &module,
                        entry_point: Some(entry),
                        compilation_options: wgpu::PipelineCompilationOptions {
                            constants,
                            ..Default::default()
                        },
                        cache: None,
                    })
            })
            .collect();
        pop_scope(guard, "creating a compute pipeline")?;
        Ok(Self {
            label,
            pipelines,
            group_counts: entries.iter().map(|e| e.1.min(layouts.len())).collect(),
            layouts,
            bindings: groups.iter().flat_map(|g| g.iter().copied()).collect(),
        })
    }

    /// A bind group of `group` from (binding name, buffer) pairs; every declared binding of
    /// the group must be given, and only those.
    pub fn bind_group(
        &self,
        ctx: &GpuContext,
        group: u32,
        buffers: &[(&str, &wgpu::Buffer)],
    ) -> Result<wgpu::BindGroup, GpuError> {
        let decls: Vec<&BindingDecl> = self.bindings.iter().filter(|b| b.group == group).collect();
        let layout = self.layouts.get(group as usize).ok_or_else(|| {
            GpuError::InvalidInput(format!("{}: no bind group {group}", self.label))
        })?;
        let mut entries = Vec::with_capacity(decls.len());
        for (name, buffer) in buffers {
            let decl = decls.iter().find(|d| d.name == *name).ok_or_else(|| {
                GpuError::InvalidInput(format!(
                    "{}: group {group} declares no binding `{name}`",
                    self.label
                ))
            })?;
            entries.push(wgpu::BindGroupEntry {
                binding: decl.binding,
                resource: buffer.as_entire_binding(),
            });
        }
        if let Some(missing) = decls
            .iter()
            .find(|d| !buffers.iter().any(|(n, _)| *n == d.name))
        {
            return Err(GpuError::InvalidInput(format!(
                "{}: binding `{}` of group {group} not given",
                self.label, missing.name
            )));
        }
        let guard = ctx.device.push_error_scope(wgpu::ErrorFilter::Validation);
        let bind = ctx.device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some(self.label),
            layout,
            entries: &entries,
        });
        pop_scope(guard, "creating a bind group")?;
        Ok(bind)
    }

    /// The label given at compile time.
    pub fn label(&self) -> &'static str {
        self.label
    }

    /// Sets the pipeline of entry point `entry` (its index in [`Self::with_entries`]'s list)
    /// and the bind groups 0, 1, … (as many as it binds) on `pass`, ready for a dispatch.
    pub fn encode(
        &self,
        pass: &mut wgpu::ComputePass<'_>,
        entry: usize,
        groups: &[&wgpu::BindGroup],
    ) {
        pass.set_pipeline(&self.pipelines[entry]);
        for (i, g) in groups.iter().take(self.group_counts[entry]).enumerate() {
            pass.set_bind_group(i as u32, *g, &[]);
        }
    }

    /// Encodes one dispatch of `workgroups` with the bind groups 0, 1, … and waits for it.
    /// Returns its duration: GPU timestamps around the pass when `timestamps` is set and the
    /// device has them, else the host wall clock from submit to completion.
    pub fn dispatch(
        &self,
        ctx: &GpuContext,
        groups: &[&wgpu::BindGroup],
        workgroups: [u32; 3],
        timestamps: bool,
    ) -> Result<(Duration, TimingSource), GpuError> {
        let mut timer = timestamps.then(|| PassTimer::new(ctx));
        let guard = ctx.device.push_error_scope(wgpu::ErrorFilter::Validation);
        let mut enc = ctx
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some(self.label),
            });
        {
            let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor {
                label: Some(self.label),
                timestamp_writes: timer.as_ref().and_then(PassTimer::writes),
            });
            pass.set_pipeline(&self.pipelines[0]);
            for (i, g) in groups.iter().enumerate() {
                pass.set_bind_group(i as u32, *g, &[]);
            }
            pass.dispatch_workgroups(workgroups[0], workgroups[1], workgroups[2]);
        }
        if let Some(t) = &timer {
            t.resolve(&mut enc);
        }
        pop_scope(guard, "encoding a dispatch")?;
        if let Some(t) = &mut timer {
            t.mark_submit();
        }
        let t0 = Instant::now();
        ctx.queue.submit([enc.finish()]);
        wait(ctx)?;
        let wall = t0.elapsed();
        match &timer {
            Some(t) => t.elapsed(ctx),
            None => Ok((wall, TimingSource::WallClock)),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::shader::{CONFORMANCE, PATHTRACE, PATHTRACE_NARROW, validate};

    /// Every binding naga reflects from `shader`, as declarations.
    fn reflected(shader: &ComposedShader) -> Vec<BindingDecl> {
        let module = validate(shader).unwrap_or_else(|e| panic!("{e}"));
        let mut out: Vec<BindingDecl> = module
            .global_variables
            .iter()
            .filter_map(|(_, v)| {
                let b = v.binding.as_ref()?;
                let kind = match v.space {
                    naga::AddressSpace::Uniform => BindingKind::Uniform,
                    naga::AddressSpace::Storage { access } => BindingKind::Storage {
                        read_only: !access.contains(naga::StorageAccess::STORE),
                    },
                    other => panic!("{}: unexpected address space {other:?}", shader.name),
                };
                let name: &'static str = Box::leak(v.name.clone()?.into_boxed_str());
                Some(BindingDecl {
                    name,
                    group: b.group,
                    binding: b.binding,
                    kind,
                })
            })
            .collect();
        out.sort_by_key(|d| (d.group, d.binding));
        out
    }

    fn declared(groups: &[&[BindingDecl]]) -> Vec<BindingDecl> {
        let mut out: Vec<BindingDecl> = groups.iter().flat_map(|g| g.iter().copied()).collect();
        for (g, decls) in groups.iter().enumerate() {
            assert!(decls.iter().all(|d| d.group == g as u32), "group {g} slice");
        }
        out.sort_by_key(|d| (d.group, d.binding));
        out
    }

    #[test]
    fn bindings_match_naga_reflection() {
        for shader in [&PATHTRACE, &PATHTRACE_NARROW] {
            assert_eq!(
                declared(&crate::pathtrace::renderer::PATHTRACE_GROUPS),
                reflected(shader),
                "{}",
                shader.name
            );
        }
        for shader in [
            &crate::shader::PATHTRACE_WAVEFRONT,
            &crate::shader::PATHTRACE_WAVEFRONT_NARROW,
        ] {
            assert_eq!(
                declared(&crate::pathtrace::wavefront::WAVEFRONT_GROUPS),
                reflected(shader),
                "{}",
                shader.name
            );
        }
        assert_eq!(
            declared(&crate::kernel::CONFORMANCE_GROUPS),
            reflected(&CONFORMANCE)
        );
        assert_eq!(
            declared(&crate::bench_brdf::BENCH_BRDF_GROUPS),
            reflected(&crate::shader::BENCH_BRDF)
        );
    }
}
