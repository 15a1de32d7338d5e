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

std::vector<double> GpuTimestamps::intervalsMs() const {
  std::vector<double> ms;
  GLuint64 previous = 0;
  for (size_t i = 0; i < queries_.size(); ++i) {
    GLuint64 now = 0;
    glGetQueryObjectui64v(queries_[i], GL_QUERY_RESULT, &now);
    if (i > 0) ms.push_back(now >= previous ? static_cast<double>(now - previous) * 1e-6 : 0.0);
    previous = now;
  }
  return ms;
}

}  // namespace raymarch::gpu
