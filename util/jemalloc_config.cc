// Linked into executables only (see sg_use_fast_allocator in cmake/).
//
// The network allocates and frees large tensors at every step; with glibc
// (or jemalloc's default decay) freed pages go back to the OS and every reuse
// page-faults. On this project's VMs that made a 2048-keypoint fp32 forward
// 4.5x slower (16.7 s vs 3.7 s, docs/BENCHMARKS.md). Keeping freed pages
// (no dirty/muzzy decay) trades resident memory for speed.
//
// lg_extent_max_active_fit: by default jemalloc refuses to split a free
// extent more than 64x the request. Without decay, a freed multi-GB block
// (the training pair cache's load buffer) then absorbs every adjacent
// per-step free and can never be reused, so each step maps fresh pages:
// training on a 6,000-pair cache grew ~150 MB per step until the OOM killer
// (docs/TRAINING.md). Allowing any split keeps it flat (measured 6.9 GB).
extern "C" {
// Read by jemalloc at start-up; ignored when jemalloc is not the allocator.
const char* malloc_conf = "dirty_decay_ms:-1,muzzy_decay_ms:-1,retain:true,lg_extent_max_active_fit:30";
}
