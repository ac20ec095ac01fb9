// The ThreadSanitizer job's control (cmake/dev.sh, test/tsan/tsan_check.py): a data race in
// comutar's namespace, which the job must see. If the checker stops failing on this program's
// report, the job would pass whatever the DDS tests do.
#include <iostream>
#include <thread>

namespace comutar::tsan_probe {

int counter = 0;  // written by two threads, unguarded: the race

void bump() {
  for (int i = 0; i < 1000; ++i) ++counter;
}

}  // namespace comutar::tsan_probe

int main() {
  std::thread a(comutar::tsan_probe::bump);
  std::thread b(comutar::tsan_probe::bump);
  a.join();
  b.join();
  std::cout << "counter " << comutar::tsan_probe::counter << "\n";
  return 0;
}
