// cxx_probe: checks that a C++ program linked against libstdc++ and libpthread runs in the guest:
// threads, a mutex and a condition variable, the monotonic clock (std::chrono::steady_clock), a
// thrown and caught exception (libgcc_s unwinding), iostreams, and a file written under /tmp.
//
//   cxx_probe OUT_FILE      prints one line "cxx_probe ok ..." and writes it to OUT_FILE too
#include <chrono>
#include <condition_variable>
#include <fstream>
#include <iostream>
#include <mutex>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

int main(int argc, char** argv) {
    if (argc != 2) {
        std::cerr << "usage: cxx_probe OUT_FILE\n";
        return 2;
    }
    const auto t0 = std::chrono::steady_clock::now();

    // Four threads each add their share under a mutex; the main thread waits on a condvar.
    std::mutex m;
    std::condition_variable cv;
    long total = 0;
    int done = 0;
    std::vector<std::thread> threads;
    for (int t = 0; t < 4; ++t) {
        threads.emplace_back([&, t] {
            long local = 0;
            for (int i = 1; i <= 1000; ++i) local += i * (t + 1);
            std::lock_guard<std::mutex> lock(m);
            total += local;
            ++done;
            cv.notify_one();
        });
    }
    {
        std::unique_lock<std::mutex> lock(m);
        cv.wait(lock, [&] { return done == 4; });
    }
    for (auto& th : threads) th.join();
    const long expected = 500500L * (1 + 2 + 3 + 4);

    // An exception across a function boundary.
    bool caught = false;
    try {
        [] { throw std::runtime_error("probe"); }();
    } catch (const std::runtime_error& e) {
        caught = std::string(e.what()) == "probe";
    }

    // /tmp is writable and reads back.
    const std::string tmp = "/tmp/cxx_probe.txt";
    { std::ofstream(tmp) << "tmp-ok\n"; }
    std::string back;
    { std::ifstream in(tmp); std::getline(in, back); }

    // steady_clock advances across a 1 ms sleep.
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
    const auto elapsed_us =
        std::chrono::duration_cast<std::chrono::microseconds>(std::chrono::steady_clock::now() - t0).count();

    const bool ok = total == expected && caught && back == "tmp-ok" && elapsed_us >= 1000;
    const std::string line = std::string("cxx_probe ") + (ok ? "ok" : "FAILED") + " threads=4 total=" +
                             std::to_string(total) + " expected=" + std::to_string(expected) +
                             " exception=" + (caught ? "caught" : "missed") + " tmp=" + back +
                             " steady_elapsed_us=" + std::to_string(elapsed_us);
    std::cout << line << std::endl;
    std::ofstream(argv[1]) << line << "\n";
    return ok ? 0 : 1;
}
