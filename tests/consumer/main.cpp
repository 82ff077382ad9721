// Embeds shaketraj: loads a table, evaluates the model in a loop, prints the oil-column frequency
// and the specimen mode counts the installed library was built for.
#include <cstdio>
#include <shaketraj/io/table_config.hpp>
#include <shaketraj/models/linearization.hpp>
#include <shaketraj/models/shaketable.hpp>
#include <shaketraj/models/table_model.hpp>

int main(int argc, char** argv) {
  if (argc < 2) return 2;
  const shaketraj::TableConfig t = shaketraj::loadTableConfig(argv[1]);
  const shaketraj::ShaketableModel<double> model(t.params);
  shaketraj::ShaketableModel<double>::Data d;
  shaketraj::ShaketableModel<double>::State x = shaketraj::ShaketableModel<double>::State::Zero();
  const shaketraj::ShaketableModel<double>::Input u(0.5e-3);
  for (int k = 0; k < 1000; ++k) {  // explicit Euler at 1 ms, as a control loop would
    model.calc(d, x, u);
    x += 1e-5 * d.f;
  }
  const double f = shaketraj::linearizeAtMidStroke(t.params).omega / (2.0 * 3.141592653589793);
  std::printf("oil-column frequency %.3f Hz, v after 10 ms %.4f m/s, specimen modes up to %d\n", f, x(1),
              shaketraj::kMaxSpecimenModes);
  return (f > 36.0 && f < 37.5 && x(1) > 0.0 && shaketraj::kMaxSpecimenModes >= 1) ? 0 : 1;
}
