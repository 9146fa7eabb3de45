// Uses the installed robot client: a client for a server that is not there (it must say
// so without throwing), and a frame message built for it.
#include <cstdio>

#include "pose/client/recording.hpp"
#include "pose/client/robot_client.hpp"

int main() {
  pose::client::ClientOptions options;
  options.target = "127.0.0.1:1";  // nothing listens there
  pose::client::RobotClient client(options);
  const bool connected = client.waitForConnected(0.2);
  pose::v1::SensorFrame frame;
  frame.set_mission_time_s(1.5);
  std::printf("client consumer: connected=%d, frame of %zu bytes\n", connected ? 1 : 0, frame.ByteSizeLong());
  return connected ? 1 : 0;
}
