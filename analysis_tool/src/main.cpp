// rths-analyze entry point (command line comes with the solver).
#include <cstdio>
int main() {
  std::puts("rths-analyze: under construction");
  return 0;
}
