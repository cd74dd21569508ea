// Trial sheets (motionkit/io/metadata.hpp): read_trial_sheet, then apply_trial_sheet on two
// trials (subject s1, trials 1 and 2) so that matching and the metadata copy run too.

#include <Eigen/Core>
#include <vector>

#include "fuzz_support.hpp"
#include "motionkit/io/metadata.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace motionkit;
  const auto path = fuzz::write_input(data, size, "trials.csv");
  fuzz::expect_errors_only("sheet", [&] {
    const TrialSheet sheet = read_trial_sheet(path);
    std::vector<Trial> trials(2);
    for (int i = 0; i < 2; ++i) {
      trials[i].subject = "s1";
      trials[i].id = std::to_string(i + 1);
      trials[i].t = Eigen::VectorXd::LinSpaced(3, 0.0, 0.02);
      trials[i].positions = Eigen::MatrixXd::Zero(3, 2);
    }
    const SheetMatch match = apply_trial_sheet(sheet, trials);
    fuzz::note(std::to_string(sheet.rows.size()) + " rows, " + std::to_string(match.unused_rows.size()) + " unused");
  });
  return 0;
}
