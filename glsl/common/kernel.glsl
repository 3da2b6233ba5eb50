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

// A test kernel's operation (glsl/tests): the pipeline's SPEC_OPERATION when one is set (the
// driver then drops every other operation's code before it compiles), else the case's own.
int test_operation(float from_case) {
    return SPEC_OPERATION != SPEC_OPERATION_ANY ? int(SPEC_OPERATION) : int(from_case);
}
#endif
