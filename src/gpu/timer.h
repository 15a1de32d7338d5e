// GPU time of a stretch of GL commands, from a GL_TIME_ELAPSED timer query.
//
//   raymarch::gpu::GpuTimer timer;
//   timer.begin(); glDispatchCompute(...); timer.end();
//   double gpuMs = timer.resultMs();  // waits for the GPU
#pragma once

namespace raymarch::gpu {

class GpuTimer {
 public:
  GpuTimer();
  ~GpuTimer();
  GpuTimer(const GpuTimer&) = delete;
  GpuTimer& operator=(const GpuTimer&) = delete;

  void begin();
  void end();
  // Milliseconds between begin() and end(); blocks until the result is available.
  double resultMs() const;

 private:
  unsigned query_ = 0;
};

}  // namespace raymarch::gpu
