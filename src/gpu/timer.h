// GPU time of a stretch of GL commands, from a GL_TIME_ELAPSED timer query; and the times
// between points of a command stream, from GL_TIMESTAMP queries.
//
//   raymarch::gpu::GpuTimer timer;
//   timer.begin(); glDispatchCompute(...); timer.end();
//   double gpuMs = timer.resultMs();  // waits for the GPU
//
//   raymarch::gpu::GpuTimestamps marks(3);
//   marks.mark(0); glDispatchCompute(...); marks.mark(1); glDispatchCompute(...); marks.mark(2);
//   std::vector<double> ms = marks.intervalsMs();  // ms[1]: the second dispatch
#pragma once

#include <vector>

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

class GpuTimestamps {
 public:
  explicit GpuTimestamps(int count);
  ~GpuTimestamps();
  GpuTimestamps(const GpuTimestamps&) = delete;
  GpuTimestamps& operator=(const GpuTimestamps&) = delete;

  // Records the GPU's time once the commands before it have completed (glQueryCounter).
  void mark(int index);
  // Milliseconds from each mark of the last marking to the next (count - 1 of them); blocks
  // until all are available.
  std::vector<double> intervalsMs() const;

 private:
  std::vector<unsigned> queries_;
};

}  // namespace raymarch::gpu
