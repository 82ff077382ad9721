#include "shaketraj/solvers/pronto_options.hpp"

namespace shaketraj {

const char* toString(ProntoBackend b) {
  switch (b) {
    case ProntoBackend::Discrete:
      return "discrete";
    case ProntoBackend::Continuous:
      return "continuous";
  }
  return "unknown";
}

}  // namespace shaketraj
