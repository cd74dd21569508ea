#pragma once
// The parts of the extension module, each in its own source.

#include <pybind11/pybind11.h>

namespace motionkit::python {

// Trial, reading every input format, results files (io.cpp).
void bind_io(pybind11::module_& m);
// Smoothing, segmentation, fits, invariants, Fitts, the pipeline (analysis.cpp).
void bind_analysis(pybind11::module_& m);

}  // namespace motionkit::python
