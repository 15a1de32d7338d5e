#include "gpu/timer.h"

#include <epoxy/gl.h>

namespace raymarch::gpu {

GpuTimer::GpuTimer() { glGenQueries(1, &query_); }
GpuTimer::~GpuTimer() { glDeleteQueries(1, &query_); }
void GpuTimer::begin() { glBeginQuery(GL_TIME_ELAPSED, query_); }
void GpuTimer::end() { glEndQuery(GL_TIME_ELAPSED); }

double GpuTimer::resultMs() const {
  GLuint64 nanoseconds = 0;
  glGetQueryObjectui64v(query_, GL_QUERY_RESULT, &nanoseconds);
  return static_cast<double>(nanoseconds) * 1e-6;
}

GpuTimestamps::GpuTimestamps(int count) : queries_(static_cast<size_t>(count)) {
  glGenQueries(count, queries_.data());
}
GpuTimestamps::~GpuTimestamps() { glDeleteQueries(static_cast<GLsizei>(queries_.size()), queries_.data()); }
void GpuTimestamps::mark(int index) { glQueryCounter(queries_[static_cast<size_t>(index)], GL_TIMESTAMP); }

double GpuTimestamps::betweenMs(int from, int to) const {
  GLuint64 a = 0, b = 0;
  glGetQueryObjectui64v(queries_[static_cast<size_t>(from)], GL_QUERY_RESULT, &a);
  glGetQueryObjectui64v(queries_[static_cast<size_t>(to)], GL_QUERY_RESULT, &b);
  return b >= a ? static_cast<double>(b - a) * 1e-6 : 0.0;
}

}  // namespace raymarch::gpu
