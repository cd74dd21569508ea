#include "motionkit/io/mat.hpp"

#include <H5Epublic.h>
#include <matio.h>

#include <algorithm>
#include <cstdint>
#include <memory>
#include <mutex>

#include "motionkit/core/error.hpp"
#include "motionkit/core/units.hpp"
#include "text.hpp"

namespace motionkit {
namespace {

std::string g_matio_message;

void capture_matio_log(int, char* message) {
  if (message) g_matio_message = message;
}

// matio's logging is process-wide: Mat_LogInitFunc sets its one log function and, in builds
// with MAT 7.3 (HDF5) support such as Debian's, HDF5's automatic error handler of the default
// stack. For one read this scope holds a lock (so that concurrent reads share the captured
// message), routes matio's messages into g_matio_message, and on exit leaves matio silent as it
// starts (Mat_LogClose: no log function; matio offers no way to read a host's) and puts back
// the HDF5 error handler the host had.
class MatioLogScope {
 public:
  MatioLogScope() : lock_(mutex()) {
    H5Eget_auto2(H5E_DEFAULT, &hdf5_handler_, &hdf5_data_);
    Mat_LogInitFunc("motionkit", capture_matio_log);
    g_matio_message.clear();
  }
  ~MatioLogScope() {
    Mat_LogClose();
    H5Eset_auto2(H5E_DEFAULT, hdf5_handler_, hdf5_data_);
  }
  MatioLogScope(const MatioLogScope&) = delete;
  MatioLogScope& operator=(const MatioLogScope&) = delete;

 private:
  static std::mutex& mutex() {
    static std::mutex m;
    return m;
  }
  std::lock_guard<std::mutex> lock_;
  H5E_auto2_t hdf5_handler_ = nullptr;
  void* hdf5_data_ = nullptr;
};

struct MatCloser {
  void operator()(mat_t* m) const { Mat_Close(m); }
};
struct VarFreer {
  void operator()(matvar_t* v) const { Mat_VarFree(v); }
};
using MatPtr = std::unique_ptr<mat_t, MatCloser>;
using VarPtr = std::unique_ptr<matvar_t, VarFreer>;

template <typename T>
void copy_as_double(const void* data, size_t n, double* out) {
  const T* p = static_cast<const T*>(data);
  for (size_t i = 0; i < n; ++i) out[i] = static_cast<double>(p[i]);
}

// The variable as a rows × cols double matrix (column-major, as MATLAB stores it).
Eigen::MatrixXd to_matrix(const matvar_t* var, const std::string& where) {
  if (!var) throw InputError(where + ": missing");
  if (var->rank != 2) throw InputError(where + ": has " + std::to_string(var->rank) + " dimensions; expected a 2-D matrix");
  if (var->isComplex) throw InputError(where + ": is complex; expected real numbers");
  const auto rows = static_cast<Eigen::Index>(var->dims[0]);
  const auto cols = static_cast<Eigen::Index>(var->dims[1]);
  Eigen::MatrixXd m(rows, cols);
  const size_t n = static_cast<size_t>(rows * cols);
  if (n > 0 && !var->data) throw InputError(where + ": no data");
  switch (var->class_type) {
    case MAT_C_DOUBLE: copy_as_double<double>(var->data, n, m.data()); break;
    case MAT_C_SINGLE: copy_as_double<float>(var->data, n, m.data()); break;
    case MAT_C_INT8: copy_as_double<int8_t>(var->data, n, m.data()); break;
    case MAT_C_UINT8: copy_as_double<uint8_t>(var->data, n, m.data()); break;
    case MAT_C_INT16: copy_as_double<int16_t>(var->data, n, m.data()); break;
    case MAT_C_UINT16: copy_as_double<uint16_t>(var->data, n, m.data()); break;
    case MAT_C_INT32: copy_as_double<int32_t>(var->data, n, m.data()); break;
    case MAT_C_UINT32: copy_as_double<uint32_t>(var->data, n, m.data()); break;
    case MAT_C_INT64: copy_as_double<int64_t>(var->data, n, m.data()); break;
    case MAT_C_UINT64: copy_as_double<uint64_t>(var->data, n, m.data()); break;
    default: throw InputError(where + ": is not a numeric matrix");
  }
  return m;
}

bool is_numeric(const matvar_t* var) {
  switch (var->class_type) {
    case MAT_C_DOUBLE: case MAT_C_SINGLE: case MAT_C_INT8: case MAT_C_UINT8: case MAT_C_INT16:
    case MAT_C_UINT16: case MAT_C_INT32: case MAT_C_UINT32: case MAT_C_INT64: case MAT_C_UINT64:
      return true;
    default:
      return false;
  }
}

// One trial from a time vector and a d × N (or N × d) position matrix.
Trial make_trial(const Eigen::VectorXd& t, const Eigen::MatrixXd& samples_by_coords) {
  Trial trial;
  trial.t = t;
  trial.positions = samples_by_coords;
  return trial;
}

}  // namespace

ReadResult read_mat(const std::filesystem::path& path, const ReadOptions& options) {
  const std::string label = path.string();
  const MatioLogScope logging;
  MatPtr mat(Mat_Open(label.c_str(), MAT_ACC_RDONLY));
  if (!mat) {
    throw InputError(label + ": not a readable MATLAB file" +
                     (g_matio_message.empty() ? std::string() : " (" + g_matio_message + ")"));
  }
  std::vector<std::string> names;
  std::vector<std::string> numeric_names;
  while (matvar_t* info = Mat_VarReadNextInfo(mat.get())) {
    VarPtr owned(info);
    if (info->name) {
      names.emplace_back(info->name);
      if (is_numeric(info) && info->rank == 2) numeric_names.emplace_back(info->name);
    }
  }
  std::string name = options.mat_variable;
  if (name.empty()) {
    if (std::find(names.begin(), names.end(), "demos") != names.end()) name = "demos";
    else if (numeric_names.size() == 1) name = numeric_names.front();
    else {
      throw InputError(label + ": " + std::to_string(numeric_names.size()) +
                       " numeric matrices; choose one with --mat-variable (variables: " + detail::join(names) + ")");
    }
  }
  VarPtr var(Mat_VarRead(mat.get(), name.c_str()));
  if (!var) {
    throw InputError(label + ": no variable '" + name + "' (variables: " + detail::join(names) + ")");
  }
  const std::string unit = options.unit.empty() ? "m" : options.unit;
  const double time_scale = seconds_per_time_unit(options.time_unit);
  const std::string stem = path.stem().string();
  std::vector<Trial> trials;
  ReadResult result;

  if (var->class_type == MAT_C_CELL) {
    const size_t cells = var->nbytes / std::max<size_t>(var->data_size, 1);
    for (size_t i = 0; i < cells; ++i) {
      const std::string id = stem + "_demo" + std::to_string(i + 1);
      const std::string where = label + ": " + name + "{" + std::to_string(i + 1) + "}";
      try {
        matvar_t* cell = Mat_VarGetCell(var.get(), static_cast<int>(i));
        if (!cell || cell->class_type != MAT_C_STRUCT) throw InputError(where + ": is not a struct with fields pos and t");
        Eigen::MatrixXd pos = to_matrix(Mat_VarGetStructFieldByName(cell, "pos", 0), where + ".pos");
        Eigen::MatrixXd tm = to_matrix(Mat_VarGetStructFieldByName(cell, "t", 0), where + ".t");
        if (std::min(tm.rows(), tm.cols()) != 1) throw InputError(where + ".t: is not a vector");
        Eigen::VectorXd t = Eigen::Map<Eigen::VectorXd>(tm.data(), tm.size()) * time_scale;
        if (pos.cols() != t.size()) {
          throw InputError(where + ".pos: has " + std::to_string(pos.cols()) + " columns but t has " +
                           std::to_string(t.size()) + " samples; pos must be d × N");
        }
        Trial trial = make_trial(t, pos.transpose());
        trial.id = id;
        trial.subject = options.subject;
        trial.unit = unit;
        trial.source_file = label;
        trial.source_columns = name + "{" + std::to_string(i + 1) + "}.pos,t";
        trial.metadata["demonstration"] = static_cast<double>(i + 1);
        trials.push_back(std::move(trial));
      } catch (const InputError& e) {
        result.failures.push_back({label, options.subject, id, e.what()});
      }
    }
  } else {
    Eigen::MatrixXd m = to_matrix(var.get(), label + ": " + name);
    const bool by_rows = options.mat_orientation == "rows" ||
                         (options.mat_orientation == "auto" && !(m.rows() <= 4 && m.cols() > m.rows()));
    Eigen::MatrixXd samples = by_rows ? m : Eigen::MatrixXd(m.transpose());
    const Eigen::Index time_cols = options.rate_hz > 0 ? 0 : 1;
    const Eigen::Index d = samples.cols() - time_cols;
    if (d < 1 || d > 3) {
      throw InputError(label + ": " + name + " is " + std::to_string(m.rows()) + " × " + std::to_string(m.cols()) +
                       "; with samples in " + (by_rows ? "rows" : "columns") + " that gives " + std::to_string(d) +
                       " coordinates" + (time_cols ? " after the time column" : "") +
                       "; must be 1–3 (see --mat-orientation, --rate)");
    }
    Eigen::VectorXd t(samples.rows());
    if (time_cols) t = samples.col(0) * time_scale;
    else for (Eigen::Index i = 0; i < t.size(); ++i) t(i) = options.start_time + static_cast<double>(i) / options.rate_hz;
    Trial trial = make_trial(t, samples.rightCols(d));
    trial.id = stem;
    trial.subject = options.subject;
    trial.unit = unit;
    trial.source_file = label;
    trial.source_columns = name + (by_rows ? " (rows)" : " (columns)");
    trials.push_back(std::move(trial));
  }
  detail::finish_trials(std::move(trials), options, result);
  return result;
}

}  // namespace motionkit
