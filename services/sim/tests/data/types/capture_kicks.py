"""Per-type kicks on a real rcssserver 19 (kick noise and movement noise off): for each of the
18 types (player::random_seed=42) a ball just inside the type's kickable area is kicked, one
just outside it is kicked at; the trainer's see_global shows the ball every cycle."""
import socket, subprocess, sys, time, re

BIN = "/tmp/rcss/build/rcssserver"
P, C = 16500, 16501
opts = [f"server::port={P}", f"server::coach_port={C}", f"server::olcoach_port=16502",
        "server::coach=true", "server::synch_mode=true", "player::random_seed=42",
        "server::player_rand=0", "server::ball_rand=0", "server::team_actuator_noise=true",
        "server::kick_rand_factor_l=0", "server::game_logging=false", "server::text_logging=false"]
srv = subprocess.Popen([BIN] + opts, stdout=open("/tmp/cap/kick_server.out", "w"), stderr=subprocess.STDOUT, cwd="/tmp/cap")
time.sleep(1.0)

def sock():
    s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM); s.bind(("127.0.0.1", 0)); s.settimeout(3.0); return s
pl = sock(); tr = sock()
pl.sendto(b"(init TeamA (version 19))\0", ("127.0.0.1", P))
tr.sendto(b"(init (version 19))\0", ("127.0.0.1", C))
def recv(s):
    d, a = s.recvfrom(65536)
    return d.rstrip(b"\0").decode(), a
out = open(sys.argv[1], "w")
taddr = None
while taddr is None:
    m, a = recv(tr)
    if m.startswith("(init ok)"):
        taddr = a
tr.sendto(b"(eye on)\0", taddr)
tr.sendto(b"(change_mode play_on)\0", taddr)
margins = {}
paddr = None
def tr_drain():
    tr.settimeout(0.0)
    try:
        while True:
            tm, _ = recv(tr)
            if tm.startswith("(see_global"):
                b = re.search(r"\(\(b\) (\S+) (\S+) (\S+) (\S+)\)", tm).groups()
                out.write(f"B {tm.split()[1]} " + " ".join(b) + "\n")
    except (BlockingIOError, socket.timeout):
        pass
    tr.settimeout(3.0)
# per type: cycle 0 setup (inside), 1 kick, 2..5 watch; 6 setup (outside), 7 kick, 8..9 watch
PLAN = ["in", "(kick 100 0)", "", "", "", "", "out", "(kick 100 0)", "", ""]
ti = 0; k = 0; done_all = False; t_sense = 0; warm = 3
while not done_all:
    m, a = recv(pl)
    if paddr is None and m.startswith("(init"):
        paddr = a
        continue
    if m.startswith("(player_type"):
        i = int(re.search(r"\(id (\d+)\)", m).group(1))
        margins[i] = float(re.search(r"\(kickable_margin (\S+?)\)", m).group(1))
        continue
    if m.startswith("(sense_body"):
        t_sense = int(m.split()[1])
        continue
    if m != "(think)":
        continue
    time.sleep(0.002)
    tr_drain()
    if warm > 0:
        warm -= 1
        pl.sendto(b"(done)\0", paddr); tr.sendto(b"(done)\0", taddr)
        continue
    step = PLAN[k]
    if step in ("in", "out"):
        reach = 0.3 + 0.085 + margins[ti]
        d = reach - 0.02 if step == "in" else reach + 0.02
        for c in [f"(move (ball) {(d*d-0.09)**0.5:.4f} 0.3 0 0 0)", f"(change_player_type TeamA 1 {ti})", "(move (player TeamA 1) 0 0 0 0 0)"]:
            tr.sendto(c.encode() + b"\0", taddr)
            out.write(f"T {t_sense} {c}\n")
    elif step:
        pl.sendto(step.encode() + b"\0", paddr)
        out.write(f"C {t_sense} {step}\n")
    pl.sendto(b"(done)\0", paddr)
    tr.sendto(b"(done)\0", taddr)
    k += 1
    if k == len(PLAN):
        k = 0; ti += 1
        if ti == 18:
            done_all = True
time.sleep(0.05)
tr_drain()
srv.terminate(); srv.wait()
