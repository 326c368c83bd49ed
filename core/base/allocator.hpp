#pragma once
namespace parallax {

/// Keeps freed frame-sized buffers (hundreds of KB) in the heap instead of returning them to the OS:
/// glibc otherwise maps and unmaps each one, and the page faults cost more than the image
/// processing itself (the guided filter at 320x240 went from 19 ms to 1.4 ms). Call once at start-up
/// of an application; the engine never calls it itself.
void keepFrameBuffersInHeap();

}  // namespace parallax
