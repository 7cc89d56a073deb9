//! Pure codec for the rcssserver text protocol (versions 15 and 19): parsing what a server
//! sends, formatting what a client or trainer sends. No sockets.
