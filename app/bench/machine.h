#pragma once
// `texview probe`: what this machine's cores can give a threaded frame right now. A virtual
// machine's vCPUs can differ in speed (a busy neighbour on the host core) and sit near or far
// from each other (the host moves them), and both change over minutes: a thread-scaling figure
// means little without them. Prints one JSON line.
namespace texview::app {

// Each allowed core's time on a fixed arithmetic loop (pinned, one core at a time), the best
// speed-up N threads could give over one thread on the fastest core (the sum of the speeds over
// the fastest), and the round trip of one cache line between the first core and each other.
int runProbe();

}  // namespace texview::app
