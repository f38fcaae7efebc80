#pragma once
// The C allocator's settings for this project's workloads. glibc hands blocks above its mmap
// threshold (128 KiB at first, adapting) back to the system on every free, so each training step
// and each batched forward pass maps and faults in its large activation buffers anew: about 2,400
// page faults per batch-16 forward on the development machine. Raising the mmap and trim
// thresholds keeps freed buffers in the heap for the next call.
namespace saga {

// Sets M_MMAP_THRESHOLD to 32 MiB (glibc's largest) and M_TRIM_THRESHOLD to 256 MiB, unless the
// user chose either through MALLOC_MMAP_THRESHOLD_ / MALLOC_TRIM_THRESHOLD_. Idempotent; a no-op
// where the C library is not glibc. Returns whether the settings were applied.
bool keep_freed_memory();

}  // namespace saga
