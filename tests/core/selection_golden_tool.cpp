// qp_selection_golden: writes the golden file of the selection layer's answers
// (selection_golden.h), or prints one block's lines.
//   qp_selection_golden OUT.txt          writes every block's hash
//   qp_selection_golden --lines KIND N LAST   prints the lines of one block
#include <cstdio>
#include <fstream>
#include <iostream>
#include <string>

#include "selection_golden.h"

int main(int argc, char** argv) {
  if (argc == 5 && std::string(argv[1]) == "--lines") {
    qp::testing::golden_lines(argv[2], std::stoi(argv[3]), std::stoi(argv[4]),
                              [](const std::string& s) { std::cout << s << '\n'; });
    return 0;
  }
  if (argc != 2) {
    std::cerr << "usage: qp_selection_golden OUT.txt | --lines KIND N LAST\n";
    return 2;
  }
  std::ofstream out(argv[1]);
  out << "# kind n last items fnv1a64 (tests/core/selection_golden.h)\n";
  for (const auto& b : qp::testing::golden_blocks()) {
    char hash[17];
    std::snprintf(hash, sizeof hash, "%016llx", static_cast<unsigned long long>(b.hash));
    out << b.kind << ' ' << b.n << ' ' << b.last << ' ' << b.items << ' ' << hash << '\n';
  }
  return out ? 0 : 1;
}
