// The same Pinocchio calls compiled three ways, for `bench.sh --builds`: is the
// harness's build (header templates at -march=native) Pinocchio's fastest here?
//
//   lib     PINOCCHIO_ENABLE_TEMPLATE_INSTANTIATION, Eigen::VectorXd arguments: the
//           explicit instantiations inside the wheel's libpinocchio_default (SSE2)
//   native  as harness.cpp: header templates, -march=native, Eigen kept at 16 bytes
//   generic header templates, no -march (SSE2, as the wheel)
//
// For each URDF given: the best of 7 runs of 20000 calls, cycling 256 random states
// (Eigen's Random, angles in ±π), of crba, rnea and aba with Data preallocated.
#include <chrono>
#include <cstdio>
#include <vector>

#include <pinocchio/algorithm/aba.hpp>
#include <pinocchio/algorithm/crba.hpp>
#include <pinocchio/algorithm/rnea.hpp>
#include <pinocchio/multibody.hpp>
#include <pinocchio/parsers/urdf.hpp>

int main(int argc, char ** argv)
{
  for (int r = 1; r < argc; ++r)
  {
    pinocchio::Model m;
    pinocchio::urdf::buildModel(argv[r], m);
    pinocchio::Data d(m);
    std::vector<Eigen::VectorXd> q, v, a;
    for (int i = 0; i < 256; ++i)
    {
      q.push_back(Eigen::VectorXd::Random(m.nq) * 3.14159);
      v.push_back(Eigen::VectorXd::Random(m.nv));
      a.push_back(Eigen::VectorXd::Random(m.nv));
    }
    auto time = [&](const char * name, auto f) {
      double best = 1e30;
      for (int rep = 0; rep < 7; ++rep)
      {
        const int n = 20000;
        const auto t0 = std::chrono::steady_clock::now();
        for (int i = 0; i < n; ++i)
          f(i & 255);
        const double t =
          std::chrono::duration<double, std::nano>(std::chrono::steady_clock::now() - t0).count() / n;
        best = t < best ? t : best;
      }
      std::printf("  %s %.0f ns", name, best);
    };
    std::printf("%s (nv = %d):", m.name.c_str(), m.nv);
    time("crba", [&](int i) { pinocchio::crba(m, d, q[i]); });
    time("rnea", [&](int i) { pinocchio::rnea(m, d, q[i], v[i], a[i]); });
    time("aba", [&](int i) { pinocchio::aba(m, d, q[i], v[i], a[i]); });
    std::printf("\n");
  }
}
