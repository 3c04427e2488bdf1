// Test harness of plugins/rescale_kernels.h (tests/test_fix_rescale.py compiles and runs it):
// reads an operation name and its numbers on stdin, prints the results with 17 digits.
#include "rescale_kernels.h"

#include <cstdio>
#include <iostream>
#include <string>
#include <vector>

using namespace IHSRescale;

int main()
{
  std::string op;
  std::cin >> op;
  std::vector<double> x;
  double value;
  if (op == "record") {    // first per_decade spacing count -> record_tau(1..count)
    double first, spacing;
    int per_decade;
    long count;
    std::cin >> first >> per_decade >> spacing >> count;
    for (long i = 1; i <= count; i++) printf("%.17g\n", record_tau(i, first, per_decade, spacing));
    return 0;
  }
  while (std::cin >> value) x.push_back(value);
  if (op == "sum") {    // values -> compensated sum
    CompensatedSum s;
    for (double v : x) s.add(v);
    printf("%.17g\n", s.value());
  } else if (op == "clocks") {    // (steps dt dissipated natoms s) per chunk -> log λ, λ, t, D
    Clocks c;
    for (size_t k = 0; k + 4 < x.size(); k += 5) {
      c.advance(x[k], x[k + 1], x[k + 2], x[k + 3]);
      c.rescale(x[k + 4]);
    }
    printf("%.17g %.17g %.17g %.17g %.17g\n", c.log_lambda.value(), c.lambda(), c.time.value(),
           c.dissipated.value(), c.real_energy(1.0));
  } else if (op == "rate") {    // ratio0 smoothing then (dtau dt e0 e1) per chunk -> ratios
    RateModel m;
    m.start(x[0], x[1]);
    for (size_t k = 2; k + 3 < x.size(); k += 4) {
      m.update(x[k], x[k + 1], x[k + 2], x[k + 3]);
      printf("%.17g\n", m.ratio());
    }
  } else if (op == "factor") {    // rule omega_ref T_ref omega_sim E_sim -> s
    printf("%.17g\n", rescaling_factor(static_cast<int>(x[0]), x[1], x[2], x[3], x[4]));
  } else {
    fprintf(stderr, "unknown operation %s\n", op.c_str());
    return 2;
  }
  return 0;
}
