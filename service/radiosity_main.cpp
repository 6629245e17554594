#include "service/cli.h"

int main(int argc, char** argv) { return rad::cli::run(argc, argv); }
