#include "convert.hpp"

#include <cstring>

#include "motionkit/core/error.hpp"

namespace motionkit::python {

namespace {

template <class Owned, class T>
py::array_t<T> adopt(Owned* owned, T* data, std::vector<py::ssize_t> shape, std::vector<py::ssize_t> strides) {
  py::capsule free_when_done(owned, [](void* p) { delete static_cast<Owned*>(p); });
  return py::array_t<T>(std::move(shape), std::move(strides), data, free_when_done);
}

}  // namespace

py::array_t<double> to_numpy(Eigen::MatrixXd&& m, bool as_vector) {
  auto* owned = new Eigen::MatrixXd(std::move(m));
  const auto rows = static_cast<py::ssize_t>(owned->rows()), cols = static_cast<py::ssize_t>(owned->cols());
  constexpr auto item = static_cast<py::ssize_t>(sizeof(double));
  if (as_vector) return adopt(owned, owned->data(), {rows * cols}, {item});
  return adopt(owned, owned->data(), {rows, cols}, {item, item * rows});
}

py::array_t<double> to_numpy(Eigen::VectorXd&& v) {
  auto* owned = new Eigen::VectorXd(std::move(v));
  return adopt(owned, owned->data(), {static_cast<py::ssize_t>(owned->size())}, {sizeof(double)});
}

py::array_t<std::uint8_t> to_numpy(std::vector<std::uint8_t>&& v) {
  auto* owned = new std::vector<std::uint8_t>(std::move(v));
  return adopt(owned, owned->data(), {static_cast<py::ssize_t>(owned->size())}, {1});
}

Eigen::MatrixXd to_matrix(const py::array& a, const char* name) {
  using RowMajor = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  if (a.ndim() != 1 && a.ndim() != 2) {
    throw InputError(std::string(name) + ": an array of " + std::to_string(a.ndim()) +
                     " dimensions; one row per sample (N × d) or one value per sample (N)");
  }
  // One copy into the matrix: a C-ordered float64 array (numpy's default) is read row by
  // row, anything else is first made a Fortran-ordered float64 array.
  if (a.ndim() == 2 && py::isinstance<py::array_t<double, py::array::c_style>>(a)) {
    const auto c = py::array_t<double, py::array::c_style>::ensure(a);
    return Eigen::Map<const RowMajor>(c.data(), c.shape(0), c.shape(1));
  }
  const auto f = py::array_t<double, py::array::f_style | py::array::forcecast>::ensure(a);
  if (!f) throw InputError(std::string(name) + ": not convertible to a float64 array");
  if (f.ndim() == 1) return Eigen::Map<const Eigen::VectorXd>(f.data(), f.shape(0));
  return Eigen::Map<const Eigen::MatrixXd>(f.data(), f.shape(0), f.shape(1));
}

Eigen::VectorXd to_vector(const py::array& a, const char* name) {
  const auto f = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(a);
  if (!f) throw InputError(std::string(name) + ": not convertible to a float64 array");
  if (f.ndim() != 1) {
    throw InputError(std::string(name) + ": an array of " + std::to_string(f.ndim()) + " dimensions; one value per sample (N)");
  }
  return Eigen::Map<const Eigen::VectorXd>(f.data(), f.shape(0));
}

py::dict table_to_python(Table&& table) {
  py::dict data;
  py::list names;
  for (size_t c = 0; c < table.names.size(); ++c) {
    names.append(table.names[c]);
    auto& column = table.columns[c];
    py::object value;
    if (auto* d = std::get_if<std::vector<double>>(&column)) {
      py::array_t<double> a(static_cast<py::ssize_t>(d->size()));
      if (!d->empty()) std::memcpy(a.mutable_data(), d->data(), d->size() * sizeof(double));
      value = a;
    } else if (auto* i = std::get_if<std::vector<int64_t>>(&column)) {
      py::array_t<int64_t> a(static_cast<py::ssize_t>(i->size()));
      if (!i->empty()) std::memcpy(a.mutable_data(), i->data(), i->size() * sizeof(int64_t));
      value = a;
    } else {
      py::list strings;
      for (const auto& s : std::get<std::vector<std::string>>(column)) strings.append(py::str(s));
      value = strings;
    }
    data[py::str(table.names[c])] = value;
  }
  py::dict out;
  out["columns"] = names;
  out["data"] = data;
  return out;
}

py::object to_python(const MetaValue& value) {
  if (const auto* d = std::get_if<double>(&value)) return py::float_(*d);
  return py::str(std::get<std::string>(value));
}

MetaValue to_meta(const py::handle& value, const std::string& key) {
  if (py::isinstance<py::str>(value)) return value.cast<std::string>();
  if (py::isinstance<py::bool_>(value) || py::isinstance<py::int_>(value) || py::isinstance<py::float_>(value)) {
    return value.cast<double>();
  }
  try {
    return value.cast<double>();
  } catch (const py::cast_error&) {
    throw InputError("metadata '" + key + "': " + py::repr(value).cast<std::string>() +
                     " is neither a number nor a string");
  }
}

py::dict metadata_to_python(const std::map<std::string, MetaValue>& metadata) {
  py::dict out;
  for (const auto& [k, v] : metadata) out[py::str(k)] = to_python(v);
  return out;
}

}  // namespace motionkit::python
