#pragma once
// What motionkit prints to the terminal: names read from files (subjects, trials, markers,
// paths, metadata) reach the messages of std::cout and std::cerr, and a name holding a control
// character — an escape sequence that recolours, moves the cursor or retitles the terminal, a
// carriage return that overwrites a line — must not act on the terminal. Once installed, both
// streams print every C0 control character but line feed and tab, DEL, and the C1 controls
// (U+0080–U+009F) as visible escapes (\x1b, \x7f, \u009b). The progress lines' own carriage
// returns go through raw_stderr().

#include <ostream>

namespace motionkit::cli {

// Puts the escaping filter in front of std::cout and std::cerr (once; later calls do nothing).
void install_console_filter();

// stderr without the filter (for the progress lines' "\r"), in order with std::cerr's output.
std::ostream& raw_stderr();

}  // namespace motionkit::cli
