#include <cstdio>
int main() { std::puts("granflow"); }
