// Shared prologue of every stage kernel: the generated layout and the thread index.
#ifndef GLINT_KERNEL_GLSL
#define GLINT_KERNEL_GLSL
#extension GL_GOOGLE_include_directive : require
// [[dont_unroll]] on loops that exist to keep one call site of a large function.
#extension GL_EXT_control_flow_attributes : require
#include "layout.glsl"

layout(local_size_x = WORKGROUP_SIZE, local_size_y = 1, local_size_z = 1) in;

// Linear invocation index over the 2D grid of gpu::KernelSet::cmd_dispatch.
uint thread_index() {
    return gl_GlobalInvocationID.x + gl_GlobalInvocationID.y * (GRID_ROW * WORKGROUP_SIZE);
}
#endif
