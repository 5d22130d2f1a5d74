"""The network sockets a process tree listens on, read from /proc (Linux), for the security tests."""
import ipaddress
import os

# /proc/net table -> (protocol, state that counts: TCP LISTEN, or any bound UDP socket)
TABLES = {"tcp": ("tcp", "0A"), "tcp6": ("tcp", "0A"), "udp": ("udp", None), "udp6": ("udp", None)}


def process_tree(root):
    """``root`` and all its descendants (pids)."""
    parent = {}
    for d in os.listdir("/proc"):
        if d.isdigit():
            try:
                with open(f"/proc/{d}/stat") as fh:
                    parent[int(d)] = int(fh.read().rsplit(")", 1)[1].split()[1])
            except (OSError, IndexError, ValueError):
                continue
    tree, grew = {root}, True
    while grew:
        more = {p for p, pp in parent.items() if pp in tree} - tree
        tree |= more
        grew = bool(more)
    return tree


def _socket_inodes(pids):
    inodes = {}
    for pid in pids:
        try:
            fds = os.listdir(f"/proc/{pid}/fd")
        except OSError:
            continue
        for fd in fds:
            try:
                target = os.readlink(f"/proc/{pid}/fd/{fd}")
            except OSError:
                continue
            if target.startswith("socket:["):
                inodes[int(target[8:-1])] = pid
    return inodes


def _address(hexaddr):
    """Kernel's hex address (host byte order per 32-bit word) as an ip_address."""
    raw = bytes.fromhex(hexaddr)
    return ipaddress.ip_address(b"".join(raw[i:i + 4][::-1] for i in range(0, len(raw), 4)))


def listening(pids):
    """[(pid, protocol, address, port)] of the listening TCP and bound UDP sockets of ``pids``."""
    inodes, out = _socket_inodes(pids), []
    for table, (proto, state) in TABLES.items():
        with open(f"/proc/net/{table}") as fh:
            for line in fh.readlines()[1:]:
                f = line.split()
                inode = int(f[9])
                if inode in inodes and (state is None or f[3] == state):
                    addr, port = f[1].split(":")
                    out.append((inodes[inode], proto, _address(addr), int(port, 16)))
    return out


def is_loopback(address):
    mapped = getattr(address, "ipv4_mapped", None)
    return (mapped or address).is_loopback
