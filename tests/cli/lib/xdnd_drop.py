# Drops files on an X window the way a file manager does (XDND v5, text/uri-list).
import ctypes, sys, time, os
from urllib.parse import quote
C = ctypes
x = C.cdll.LoadLibrary("libX11.so.6")
x.XOpenDisplay.restype = C.c_void_p
x.XOpenDisplay.argtypes = [C.c_char_p]
x.XInternAtom.argtypes = [C.c_void_p, C.c_char_p, C.c_int]
x.XInternAtom.restype = C.c_ulong
x.XDefaultRootWindow.argtypes = [C.c_void_p]
x.XDefaultRootWindow.restype = C.c_ulong
x.XCreateSimpleWindow.argtypes = [C.c_void_p, C.c_ulong, C.c_int, C.c_int, C.c_uint, C.c_uint, C.c_uint, C.c_ulong, C.c_ulong]
x.XCreateSimpleWindow.restype = C.c_ulong
x.XSetSelectionOwner.argtypes = [C.c_void_p, C.c_ulong, C.c_ulong, C.c_ulong]
x.XFlush.argtypes = x.XCloseDisplay.argtypes = x.XPending.argtypes = [C.c_void_p]
x.XChangeProperty.argtypes = [C.c_void_p, C.c_ulong, C.c_ulong, C.c_ulong, C.c_int, C.c_int, C.c_char_p, C.c_int]
x.XTranslateCoordinates.argtypes = [C.c_void_p, C.c_ulong, C.c_ulong, C.c_int, C.c_int,
                                    C.POINTER(C.c_int), C.POINTER(C.c_int), C.POINTER(C.c_ulong)]

class ClientMessage(C.Structure):
    _fields_ = [("type", C.c_int), ("serial", C.c_ulong), ("send_event", C.c_int), ("display", C.c_void_p),
                ("window", C.c_ulong), ("message_type", C.c_ulong), ("format", C.c_int), ("data", C.c_long * 5)]
class SelectionRequest(C.Structure):
    _fields_ = [("type", C.c_int), ("serial", C.c_ulong), ("send_event", C.c_int), ("display", C.c_void_p),
                ("owner", C.c_ulong), ("requestor", C.c_ulong), ("selection", C.c_ulong), ("target", C.c_ulong),
                ("property", C.c_ulong), ("time", C.c_ulong)]
class Selection(C.Structure):
    _fields_ = [("type", C.c_int), ("serial", C.c_ulong), ("send_event", C.c_int), ("display", C.c_void_p),
                ("requestor", C.c_ulong), ("selection", C.c_ulong), ("target", C.c_ulong), ("property", C.c_ulong),
                ("time", C.c_ulong)]
class Event(C.Union):
    _fields_ = [("type", C.c_int), ("xclient", ClientMessage), ("xselectionrequest", SelectionRequest),
                ("xselection", Selection), ("pad", C.c_long * 24)]
x.XSendEvent.argtypes = [C.c_void_p, C.c_ulong, C.c_int, C.c_long, C.POINTER(Event)]
x.XNextEvent.argtypes = [C.c_void_p, C.POINTER(Event)]

target, px, py, files = int(sys.argv[1]), int(sys.argv[2]), int(sys.argv[3]), sys.argv[4:]
d = x.XOpenDisplay(None)
if not d:
    sys.exit("cannot open the display")
atom = lambda name: x.XInternAtom(d, name.encode(), 0)
root = x.XDefaultRootWindow(d)
source = x.XCreateSimpleWindow(d, root, 0, 0, 1, 1, 0, 0, 0)
uris = "".join("file://" + quote(os.path.abspath(f)) + "\r\n" for f in files).encode()
x.XSetSelectionOwner(d, atom("XdndSelection"), source, 0)

def send(kind, *data):
    e = Event()
    e.xclient.type = 33  # ClientMessage
    e.xclient.window = target
    e.xclient.message_type = atom(kind)
    e.xclient.format = 32
    for i, v in enumerate(data):
        e.xclient.data[i] = v
    x.XSendEvent(d, target, 0, 0, C.byref(e))
    x.XFlush(d)

rx, ry, child = C.c_int(), C.c_int(), C.c_ulong()
x.XTranslateCoordinates(d, target, root, px, py, C.byref(rx), C.byref(ry), C.byref(child))
send("XdndEnter", source, 5 << 24, atom("text/uri-list"), 0, 0)
send("XdndPosition", source, 0, (rx.value << 16) | ry.value, 0, atom("XdndActionCopy"))
dropped = finished = False
deadline = time.time() + 5
while time.time() < deadline and not finished:
    while x.XPending(d):
        e = Event()
        x.XNextEvent(d, C.byref(e))
        if e.type == 33 and e.xclient.message_type == atom("XdndStatus") and not dropped:
            send("XdndDrop", source, 0, 0)
            dropped = True
        elif e.type == 33 and e.xclient.message_type == atom("XdndFinished"):
            finished = True
        elif e.type == 30:  # SelectionRequest: hand over the file list
            r = e.xselectionrequest
            x.XChangeProperty(d, r.requestor, r.property, r.target, 8, 0, uris, len(uris))
            n = Event()
            n.xselection.type = 31  # SelectionNotify
            n.xselection.requestor, n.xselection.selection = r.requestor, r.selection
            n.xselection.target, n.xselection.property, n.xselection.time = r.target, r.property, r.time
            x.XSendEvent(d, r.requestor, 0, 0, C.byref(n))
            x.XFlush(d)
    time.sleep(0.01)
x.XCloseDisplay(d)
sys.exit(0 if finished else "the window did not finish the drop")
