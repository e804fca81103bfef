// The one error type of the renderer: no GPU/EGL, a GL failure, a bad asset or a missing encoder.
#pragma once

#include <stdexcept>

namespace skyprune::render {

class RenderError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace skyprune::render
