"""Per-type physics on a real rcssserver 19: for each of the 18 types (player::random_seed=42)
a player dashes, turns and coasts with the movement noise off; the trainer's see_global and
the player's sense_body are recorded every cycle."""
import socket, subprocess, sys, time

BIN = "/tmp/rcss/build/rcssserver"
P, C = 16400, 16401
opts = [f"server::port={P}", f"server::coach_port={C}", f"server::olcoach_port=16402",
        "server::coach=true", "server::synch_mode=true", "player::random_seed=42",
        "server::player_rand=0", "server::game_logging=false", "server::text_logging=false"]
srv = subprocess.Popen([BIN] + opts, stdout=open("/tmp/cap/types_server.out", "w"), stderr=subprocess.STDOUT, cwd="/tmp/cap")
time.sleep(1.0)

def sock():
    s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM); s.bind(("127.0.0.1", 0)); s.settimeout(3.0); return s

pl = sock(); tr = sock()
pl.sendto(b"(init TeamA (version 19))\0", ("127.0.0.1", P))
paddr = None
tr.sendto(b"(init (version 19))\0", ("127.0.0.1", C))
taddr = None
def recv(s):
    d, a = s.recvfrom(65536)
    return d.rstrip(b"\0").decode(), a

out = open(sys.argv[1], "w")
# the plan: per type 45 cycles: cycle 0 setup (trainer), 1..30 dash 100, 31 turn 60, 32..44 nothing
PLAN = ["setup"] + ["(dash 100)"] * 30 + ["(turn 60)"] + [""] * 13
types = list(range(18))
ti = 0; k = 0
started = False
last_body = None
tr_cmds = []
# trainer eye on so that it gets see_global and think
while True:
    try:
        m, a = recv(tr)
    except socket.timeout:
        break
    if m.startswith("(init ok)"):
        taddr = a
        tr.sendto(b"(eye on)\0", taddr)
        tr.sendto(b"(change_mode play_on)\0", taddr)
        break
# main loop driven by the player's think
import re
done_all = False
t_sense = 0
def tr_drain():
    tr.settimeout(0.0)
    try:
        while True:
            tm, _ = recv(tr)
            if tm.startswith("(see_global"):
                m2 = re.search(r'\(\(p "TeamA" 1\) (\S+) (\S+) (\S+) (\S+) (\S+) (\S+)\)', tm)
                out.write(f"G {tm.split()[1]} " + " ".join(m2.groups()[:5]) + "\n")
    except (BlockingIOError, socket.timeout):
        pass
    tr.settimeout(3.0)
while not done_all:
    m, a = recv(pl)
    if paddr is None and m.startswith("(init"):
        paddr = a
        continue
    if m.startswith("(sense_body"):
        t_sense = int(m.split()[1])
        st = re.search(r"\(stamina (\S+) (\S+) (\S+)\)", m).groups()
        sp = re.search(r"\(speed (\S+) (\S+)\)", m).groups()
        out.write(f"S {t_sense} {' '.join(st)} {' '.join(sp)}\n")
        continue
    if m != "(think)":
        continue
    time.sleep(0.002)
    tr_drain()
    step = PLAN[k]
    if step == "setup":
        t = types[ti]
        for c in ["(move (ball) 40 30 0 0 0)", f"(change_player_type TeamA 1 {t})", "(move (player TeamA 1) 0 0 0 0 0)", "(recover)"]:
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
        if ti == len(types):
            done_all = True
time.sleep(0.05)
tr_drain()
srv.terminate(); srv.wait()
