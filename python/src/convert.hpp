#pragma once
// Between motionkit's values and Python's: Eigen matrices and numpy arrays (outputs handed
// over without a copy), tables and dicts of columns, metadata values.

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <Eigen/Core>
#include <map>
#include <string>
#include <vector>

#include "motionkit/core/table.hpp"
#include "motionkit/core/trial.hpp"

namespace motionkit::python {

namespace py = pybind11;

// A float64 numpy array that takes over `m` (moved to the heap, freed with the array): N × d
// in Fortran order, or [N] when `as_vector`. No copy of the elements.
py::array_t<double> to_numpy(Eigen::MatrixXd&& m, bool as_vector = false);
py::array_t<double> to_numpy(Eigen::VectorXd&& v);
py::array_t<std::uint8_t> to_numpy(std::vector<std::uint8_t>&& v);

// A float64 array as an Eigen matrix, N × d: a 1-D array of N gives N × 1. Throws InputError
// naming `name` for any other dimension count.
Eigen::MatrixXd to_matrix(const py::array& a, const char* name);
// A 1-D float64 array as an Eigen vector. Throws InputError naming `name` otherwise.
Eigen::VectorXd to_vector(const py::array& a, const char* name);

// A table as {"columns": [names], "data": {name: numpy array or list of str}}: float64 and
// int64 columns as numpy arrays, text as a list of str. _tables.py turns it into a DataFrame.
py::dict table_to_python(Table&& table);

py::object to_python(const MetaValue& value);
MetaValue to_meta(const py::handle& value, const std::string& key);
py::dict metadata_to_python(const std::map<std::string, MetaValue>& metadata);

}  // namespace motionkit::python
