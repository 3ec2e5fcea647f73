// Eigen's kernels give the same bits on every build Roost replays across (issue 22): gcc and
// clang, -O0 and -O2, x86-64 with SSE2 and aarch64 with NEON (cmake/aarch64-toolchain.cmake).
// Each row pins a hash of the exact results of one kind of operation the modules use, on sizes
// that reach each of the product kernel's row blocks (a 10x10 and an 8x8 product round
// differently when the blocking differs). A failing row names the operation: that is where a
// build's replay would first diverge.
#include <cstdint>
#include <cstring>
#include <string>

#include <gtest/gtest.h>
#include <Eigen/Dense>
#include <Eigen/Sparse>

namespace {

class Fnv {
 public:
  void Add(double d) {
    uint64_t u;
    std::memcpy(&u, &d, sizeof u);
    h_ = (h_ ^ u) * 1099511628211ull;
  }
  template <typename M>
  void AddAll(const M& m) {
    const auto e = m.eval();
    for (Eigen::Index i = 0; i < e.size(); ++i) Add(e.data()[i]);
  }
  std::string Hex() const {
    char s[17];
    std::snprintf(s, sizeof s, "%016llx", static_cast<unsigned long long>(h_));
    return s;
  }

 private:
  uint64_t h_ = 1469598103934665603ull;
};

Eigen::MatrixXd Filled(int rows, int cols, double shift) {
  Eigen::MatrixXd a(rows, cols);
  for (int i = 0; i < rows; ++i)
    for (int j = 0; j < cols; ++j) a(i, j) = 1.0 / (1 + i + 2 * j) + shift * (i == j) + 0.01 * i;
  return a;
}

template <typename F>
std::string HashOf(F&& f) {
  Fnv h;
  f(h);
  return h.Hex();
}

TEST(EigenBits, Products) {
  EXPECT_EQ(HashOf([](Fnv& h) {
              for (int n : {3, 4, 6, 8, 10, 12, 13, 24, 36}) {
                const Eigen::MatrixXd a = Filled(n, n, 1.0);
                h.AddAll(a * a.transpose());
                h.AddAll(a.transpose() * a * a);
                h.AddAll(a * Eigen::VectorXd::LinSpaced(n, -1.0, 2.0));
              }
            }),
            "bb0a8854ef349884");
  EXPECT_EQ(HashOf([](Fnv& h) {
              Eigen::Matrix<double, 10, 10> a = Filled(10, 10, 1.0);
              Eigen::Matrix<double, 36, 36> p = Filled(36, 36, 2.0);
              Eigen::Matrix<double, 36, 3> ht = Filled(36, 3, 0.5);
              h.AddAll(a.transpose() * a * a);
              h.AddAll(p * p.transpose());
              h.AddAll(p * ht);
              h.AddAll(ht.transpose() * p * ht);
            }),
            "f2803a97ce51d058");
}

TEST(EigenBits, Reductions) {
  EXPECT_EQ(HashOf([](Fnv& h) {
              for (int n : {2, 3, 4, 5, 7, 9, 16, 37}) {
                const Eigen::VectorXd v = Eigen::VectorXd::LinSpaced(n, -0.7, 1.9);
                h.Add(v.norm());
                h.Add(v.squaredNorm());
                h.Add(v.sum());
                h.Add(v.dot(v.reverse()));
              }
              const Eigen::Vector3d w(0.1, 0.7, 1.3);
              h.Add(w.norm());
              h.Add(w.dot(Eigen::Vector3d(3, 2, 1)));
              h.AddAll(w.cross(Eigen::Vector3d(-1, 0.5, 2)));
            }),
            "687ca28d3722d76f");
}

TEST(EigenBits, Decompositions) {
  EXPECT_EQ(HashOf([](Fnv& h) {
              for (int n : {3, 6, 10, 15}) {
                const Eigen::MatrixXd a = Filled(n, n, 1.0);
                const Eigen::MatrixXd s = a * a.transpose();
                const Eigen::VectorXd r = Eigen::VectorXd::LinSpaced(n, -1.0, 1.0);
                h.AddAll(a.fullPivLu().inverse());
                h.AddAll(a.partialPivLu().solve(r));
                h.AddAll(s.llt().solve(r));
                h.AddAll(s.ldlt().solve(r));
                h.AddAll(a.triangularView<Eigen::Lower>().solve(a.transpose()));
                h.AddAll(a.colPivHouseholderQr().solve(r));
                h.AddAll(Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(s).eigenvalues());
                h.AddAll(Eigen::JacobiSVD<Eigen::MatrixXd>(a).singularValues());
              }
              const Eigen::Matrix3d m = Filled(3, 3, 1.0);
              h.AddAll(m.inverse());
              const Eigen::Matrix4d m4 = Filled(4, 4, 1.0);
              h.AddAll(m4.inverse());
            }),
            "ab1e918ce67514bd");
}

TEST(EigenBits, SparseLdlt) {
  EXPECT_EQ(HashOf([](Fnv& h) {
              const int n = 40;
              Eigen::SparseMatrix<double> a(n, n);
              std::vector<Eigen::Triplet<double>> t;
              for (int i = 0; i < n; ++i) {
                t.emplace_back(i, i, 4.0 + 0.1 * i);
                if (i + 1 < n) {
                  t.emplace_back(i, i + 1, -1.0 / (1 + i));
                  t.emplace_back(i + 1, i, -1.0 / (1 + i));
                }
              }
              a.setFromTriplets(t.begin(), t.end());
              Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> ldlt(a);
              h.AddAll(ldlt.solve(Eigen::VectorXd::LinSpaced(n, -2.0, 3.0)));
            }),
            "5672d34cf465829c");
}

}  // namespace
