// Threads started in a StopSignalsBlocked scope (the hub's device readers, libusb's event
// thread) inherit a signal mask with SIGINT and SIGTERM blocked, so a stop signal always
// reaches the frame loop's thread and never interrupts a reader's blocking read (hidapi
// reports an EINTR from poll as a failed read, and the hub would drop the device). A signal
// that comes meanwhile waits and is taken when the scope ends.
#pragma once

#include <pthread.h>

#include <csignal>

namespace vergence::application {

class StopSignalsBlocked {
public:
    StopSignalsBlocked() {
        sigset_t stop;
        sigemptyset(&stop);
        sigaddset(&stop, SIGINT);
        sigaddset(&stop, SIGTERM);
        pthread_sigmask(SIG_BLOCK, &stop, &saved_);
    }
    ~StopSignalsBlocked() { pthread_sigmask(SIG_SETMASK, &saved_, nullptr); }
    StopSignalsBlocked(const StopSignalsBlocked&) = delete;
    StopSignalsBlocked& operator=(const StopSignalsBlocked&) = delete;

private:
    sigset_t saved_;
};

}  // namespace vergence::application
