#include "app/cli/cli.hpp"

int main(int argc, char** argv) {
  return gyrocal::run_cli(argc, argv);
}
