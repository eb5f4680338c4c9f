// The anyrig command line (being written): parsing, progress and printing, no algorithms.
#include <cstdio>
int main() { std::puts("anyrig: under construction"); return 0; }
