import socket, subprocess, sys, time
BIN = "/tmp/rcss/build/rcssserver"
P = 16700
opts = [f"server::port={P}", f"server::coach_port={P+1}", f"server::olcoach_port={P+2}",
        "server::coach_w_referee=true", "server::synch_mode=true", "server::half_time=1",
        "server::nr_extra_halfs=0", "server::auto_mode=true", "server::connect_wait=60",
        "server::kick_off_wait=5", "server::game_over_wait=5",
        "server::game_logging=false", "server::text_logging=false"]
srv = subprocess.Popen([BIN] + opts, stdout=open("/tmp/cap/pen_server.out", "w"), stderr=subprocess.STDOUT, cwd="/tmp/cap")
time.sleep(1.0)
clients = []
for team, goalie in [("TeamA", True), ("TeamA", False), ("TeamB", True), ("TeamB", False)]:
    s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM); s.bind(("127.0.0.1", 0)); s.setblocking(False)
    s.sendto(f"(init {team} (version 19){' (goalie)' if goalie else ''})\0".encode(), ("127.0.0.1", P))
    clients.append([s, None])
    time.sleep(0.05)
out = open(sys.argv[1], "w")
t0 = time.time(); over = False; n = 0
while not over and time.time() - t0 < 60:
    for i, c in enumerate(clients):
        try:
            while True:
                d, a = c[0].recvfrom(65536)
                n += 1
                if c[1] is None: c[1] = a
                m = d.rstrip(b"\0").decode(errors="replace")
                if m == "(think)":
                    c[0].sendto(b"(done)\0", c[1])
                elif i == 1 and m.startswith("(hear") and "referee" in m:
                    out.write(m + "\n"); out.flush()
                    if "time_over" in m: over = True
        except BlockingIOError:
            pass
print("messages", n, "over", over, "t", time.time() - t0)
srv.terminate(); srv.wait()
