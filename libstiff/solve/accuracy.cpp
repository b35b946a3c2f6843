#include "libstiff/solve/accuracy.hpp"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "libstiff/tensor/tensor.hpp"

namespace stiff {

namespace {

std::string format(const char* fmt, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, fmt, v);
  return buf;
}

std::string quoted(const std::string& s) {
  std::string out = "\"";
  for (char c : s) out += c == '"' ? std::string("\"\"") : std::string(1, c);
  return out + "\"";
}

}  // namespace

double tensor_error(const Matrix6& A, const Matrix6& A_ref) {
  return frobenius_norm(A - A_ref) / frobenius_norm(A_ref);
}

AccuracyRow accuracy_row(const std::string& method, const std::string& setting, double seconds, const Matrix6& A,
                         const Matrix6& A_ref, const std::string& note) {
  AccuracyRow r;
  r.method = method;
  r.setting = setting;
  r.seconds = seconds;
  r.error = tensor_error(A, A_ref);
  r.symmetry_defect = major_symmetry_defect(A);
  r.symmetry_error = std::abs(r.symmetry_defect - major_symmetry_defect(A_ref));
  r.note = note;
  return r;
}

std::string accuracy_markdown(const std::vector<AccuracyRow>& rows) {
  std::ostringstream s;
  s << "| method | setting | time s | ‖A − A_ref‖/‖A_ref‖ | symmetry defect | its error | note |\n"
    << "| --- | --- | ---: | ---: | ---: | ---: | --- |\n";
  for (const auto& r : rows)
    s << "| " << r.method << " | " << r.setting << " | " << format("%.3f", r.seconds) << " | "
      << format("%.2e", r.error) << " | " << format("%.2e", r.symmetry_defect) << " | "
      << format("%.2e", r.symmetry_error) << " | " << r.note << " |\n";
  return s.str();
}

std::string accuracy_csv(const std::vector<AccuracyRow>& rows) {
  std::ostringstream s;
  s << "method,setting,seconds,error,symmetry_defect,symmetry_error,note\n";
  for (const auto& r : rows)
    s << quoted(r.method) << "," << quoted(r.setting) << "," << format("%.6g", r.seconds) << ","
      << format("%.6e", r.error) << "," << format("%.6e", r.symmetry_defect) << ","
      << format("%.6e", r.symmetry_error) << "," << quoted(r.note) << "\n";
  return s.str();
}

void write_accuracy_csv(const std::string& path, const std::vector<AccuracyRow>& rows) {
  std::ofstream f(path);
  if (!f) throw std::runtime_error(path + ": cannot open for writing (accuracy table CSV)");
  f << accuracy_csv(rows);
  if (!f) throw std::runtime_error(path + ": write failed (accuracy table CSV)");
}

}  // namespace stiff
